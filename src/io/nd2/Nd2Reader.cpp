// The Nd2 reader's entry in the registry; it recognises no file yet.
#include "io/Readers.h"

#include "core/Error.h"

namespace fluxel {
namespace {

class Nd2Reader final : public Reader {
 public:
  std::string_view name() const override { return "nd2"; }
  bool probe(const ProbeInput&) const override { return false; }
  Dataset read(const std::filesystem::path& path, const ReadOptions&) const override {
    throw Error(ErrorCode::Unsupported, path, "this format is not read yet");
  }
};

}  // namespace

std::unique_ptr<Reader> makeNd2Reader() { return std::make_unique<Nd2Reader>(); }

}  // namespace fluxel

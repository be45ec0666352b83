// The Lif reader's entry in the registry; it recognises no file yet.
#include "io/Readers.h"

#include "core/Error.h"

namespace fluxel {
namespace {

class LifReader final : public Reader {
 public:
  std::string_view name() const override { return "lif"; }
  bool probe(const ProbeInput&) const override { return false; }
  Dataset read(const std::filesystem::path& path, const ReadOptions&) const override {
    throw Error(ErrorCode::Unsupported, path, "this format is not read yet");
  }
};

}  // namespace

std::unique_ptr<Reader> makeLifReader() { return std::make_unique<LifReader>(); }

}  // namespace fluxel

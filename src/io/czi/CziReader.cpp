// The Czi reader's entry in the registry; it recognises no file yet.
#include "io/Readers.h"

#include "core/Error.h"

namespace fluxel {
namespace {

class CziReader final : public Reader {
 public:
  std::string_view name() const override { return "czi"; }
  bool probe(const ProbeInput&) const override { return false; }
  Dataset read(const std::filesystem::path& path, const ReadOptions&) const override {
    throw Error(ErrorCode::Unsupported, path, "this format is not read yet");
  }
};

}  // namespace

std::unique_ptr<Reader> makeCziReader() { return std::make_unique<CziReader>(); }

}  // namespace fluxel

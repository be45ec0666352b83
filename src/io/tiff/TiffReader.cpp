#include <cstring>
#include <memory>
#include <string>

#include "io/Readers.h"
#include "io/tiff/Dialects.h"

namespace fluxel {

namespace tiff {

TiffLayout plainLayout(TiffFile& file, const PageInfo& first) {
  TiffLayout layout;
  layout.flavour = "tiff";
  layout.type = pageVoxelType(file, first);
  layout.channels = first.samplesPerPixel;
  const tdir_t pages = file.directoryCount();
  std::size_t z = 0;
  for (tdir_t p = 0; p < pages; ++p) {
    file.setDirectory(p);
    std::uint32_t subfile = 0;
    TIFFGetFieldDefaulted(file.get(), TIFFTAG_SUBFILETYPE, &subfile);
    if (subfile & FILETYPE_REDUCEDIMAGE)
      continue;  // previews and pyramid levels
    for (std::uint16_t s = 0; s < first.samplesPerPixel; ++s) {
      layout.planes.push_back({p, s, s, z, 0});
    }
    ++z;
  }
  file.setDirectory(0);
  layout.extent = {first.width, first.height, z};
  if (auto res =
          spacingFromResolution(first.xResolution, first.yResolution, first.resolutionUnit)) {
    layout.spacing = {res->x, res->y, 1.0};
    layout.unit = res->unit;
  }
  return layout;
}

}  // namespace tiff

namespace {

bool hasTiffMagic(std::span<const std::byte> head) {
  if (head.size() < 4)
    return false;
  const auto* b = reinterpret_cast<const unsigned char*>(head.data());
  const bool little = b[0] == 'I' && b[1] == 'I' && (b[2] == 42 || b[2] == 43) && b[3] == 0;
  const bool big = b[0] == 'M' && b[1] == 'M' && b[2] == 0 && (b[3] == 42 || b[3] == 43);
  return little || big;
}

class TiffReader final : public Reader {
 public:
  std::string_view name() const override { return "tiff"; }
  bool probe(const ProbeInput& input) const override {
    return !input.isDirectory && hasTiffMagic(input.head);
  }
  Dataset read(const std::filesystem::path& path, const ReadOptions& options) const override {
    // "m": no memory map. libtiff then reads uncompressed strips straight
    // into our planes, without faulting in a mapping first.
    tiff::TiffFile file(path, "rm");
    const tiff::PageInfo first = tiff::readPageInfo(file);
    tiff::TiffLayout layout;
    if (tiff::isLsm(file)) {
      layout = tiff::lsmLayout(file, first);
    } else if (tiff::isOme(first)) {
      layout = tiff::omeLayout(file, first);
    } else if (tiff::isImageJ(first)) {
      layout = tiff::imageJLayout(file, first);
    } else {
      layout = tiff::plainLayout(file, first);
    }
    return tiff::readLayout(file, layout, options);
  }
};

}  // namespace

std::unique_ptr<Reader> makeTiffReader() {
  return std::make_unique<TiffReader>();
}

}  // namespace fluxel

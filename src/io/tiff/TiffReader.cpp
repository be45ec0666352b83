#include <algorithm>
#include <cstring>
#include <memory>
#include <optional>
#include <string>

#include "io/MemoryBudget.h"
#include "io/Readers.h"
#include "io/tiff/Dialects.h"
#include "io/tiff/TiffStructure.h"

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

tiff::TiffLayout layoutOf(tiff::TiffFile& file) {
  const tiff::PageInfo first = tiff::readPageInfo(file);
  if (tiff::isLsm(file))
    return tiff::lsmLayout(file, first);
  if (tiff::isOme(first))
    return tiff::omeLayout(file, first);
  if (tiff::isImageJ(first))
    return tiff::imageJLayout(file, first);
  return tiff::plainLayout(file, first);
}

// The layout of `file`. A truncated file (a directory, tag data or pixel data
// past the end, which libtiff passes over in silence, or metadata declaring
// planes the file lacks) is an Error(Truncated), unless `options.salvage`:
// then the layout is cut down to what is readable and `note` says what was
// kept.
tiff::TiffLayout readableLayout(tiff::TiffFile& file, const tiff::TiffStructure& structure,
                                const ReadOptions& options, std::string& note) {
  if (structure.problem && !options.salvage)
    throw Error(ErrorCode::Truncated, file.path(), *structure.problem);
  tiff::TiffLayout layout = layoutOf(file);
  if (!structure.problem && layout.missing.empty())
    return layout;
  const std::string why = structure.problem ? *structure.problem : layout.missing;
  if (!options.salvage)
    throw Error(ErrorCode::Truncated, file.path(), why);
  note = tiff::salvageLayout(file, layout, structure.completePages, structure.fileSize, why);
  return layout;
}

// The volumes of a layout of one time point, read from `file`, one per channel.
std::vector<Volume> readOneTimePoint(tiff::TiffFile& file, const tiff::TiffLayout& layout,
                                     const ReadOptions& options) {
  Dataset d = tiff::readLayout(file, layout, options);
  std::vector<Volume> volumes;
  for (std::size_t c = 0; c < d.channelCount(); ++c)
    volumes.push_back(std::move(d.volume(c, 0)));
  return volumes;
}

// The time points of a TIFF series, each read alone from the pages the
// layout gives it. The file stays open between reads: finding a page far
// into a file of many pages costs a walk from the first one.
class TiffFrames final : public FrameSource {
 public:
  TiffFrames(std::filesystem::path path, tiff::TiffLayout layout, ReadOptions options)
      : path_(std::move(path)), layout_(std::move(layout)), options_(std::move(options)) {
    options_.progress = nullptr;
  }
  std::vector<Volume> readFrame(std::size_t frame) const override {
    const std::optional<tiff::TiffLayout> one = tiff::frameLayout(layout_, frame);
    if (!one)
      throw Error(ErrorCode::Inconsistent, path_,
                  "time point " + std::to_string(frame + 1) + " has no planes");
    if (!file_)
      file_ = std::make_unique<tiff::TiffFile>(path_, "rm");
    return readOneTimePoint(*file_, *one, options_);
  }

 private:
  std::filesystem::path path_;
  tiff::TiffLayout layout_;
  ReadOptions options_;
  mutable std::unique_ptr<tiff::TiffFile> file_;  // used by one thread at a time
};

// Slabs of a TIFF series, each read from the pages that hold its planes.
class TiffSlabs final : public SlabSource {
 public:
  TiffSlabs(std::filesystem::path path, tiff::TiffLayout layout, ReadOptions options)
      : path_(std::move(path)), layout_(std::move(layout)), options_(std::move(options)) {
    options_.progress = nullptr;
  }
  std::vector<Volume> readSlab(std::size_t frame, std::size_t z0, std::size_t z1) const override {
    if (frame >= layout_.frames || z0 >= z1 || z1 > layout_.extent.z)
      throw Error(ErrorCode::InvalidArgument, path_,
                  "planes " + std::to_string(z0) + " to " + std::to_string(z1) + " of time point " +
                      std::to_string(frame + 1) + " are outside the series");
    if (!file_)
      file_ = std::make_unique<tiff::TiffFile>(path_, "rm");
    if (const std::optional<tiff::TiffLayout> slab = tiff::slabLayout(layout_, frame, z0, z1))
      return readOneTimePoint(*file_, *slab, options_);
    std::vector<Volume> volumes;
    // Raw planes interleaved with others: one plane of every channel at a time.
    for (std::size_t c = 0; c < layout_.channels; ++c) {
      Volume v = Volume::allocate(layout_.type, {layout_.extent.x, layout_.extent.y, z1 - z0});
      v.setSpacing(layout_.spacing);
      v.setUnit(layout_.unit);
      volumes.push_back(std::move(v));
    }
    for (std::size_t z = z0; z < z1; ++z) {
      const std::optional<tiff::TiffLayout> one = tiff::slabLayout(layout_, frame, z, z + 1);
      if (!one)
        throw Error(ErrorCode::Inconsistent, path_,
                    "plane " + std::to_string(z + 1) + " of time point " +
                        std::to_string(frame + 1) + " is not stored in the file");
      const std::vector<Volume> planes = readOneTimePoint(*file_, *one, options_);
      for (std::size_t c = 0; c < planes.size(); ++c) {
        const auto plane = planes[c].bytes();
        std::copy(plane.begin(), plane.end(), volumes[c].bytes().data() + (z - z0) * plane.size());
      }
    }
    return volumes;
  }

 private:
  std::filesystem::path path_;
  tiff::TiffLayout layout_;
  ReadOptions options_;
  mutable std::unique_ptr<tiff::TiffFile> file_;  // used by one thread at a time
};

class TiffReader final : public Reader {
 public:
  std::string_view name() const override { return "tiff"; }
  bool probe(const ProbeInput& input) const override {
    return !input.isDirectory && hasTiffMagic(input.head);
  }
  bool canSalvage() const override { return true; }
  Dataset read(const std::filesystem::path& path, const ReadOptions& options) const override {
    const tiff::TiffStructure structure = tiff::scanStructure(path);
    // "m": no memory map. libtiff then reads uncompressed strips straight
    // into our planes, without faulting in a mapping first.
    tiff::TiffFile file(path, "rm");
    std::string note;
    const tiff::TiffLayout layout = readableLayout(file, structure, options, note);
    Dataset dataset = tiff::readLayout(file, layout, options);
    if (!note.empty())
      dataset.addNote(note);
    return dataset;
  }
  std::optional<Dataset> openStreamed(const std::filesystem::path& path, const ReadOptions& options,
                                      std::size_t budget) const override {
    const tiff::TiffStructure structure = tiff::scanStructure(path);
    tiff::TiffFile file(path, "rm");
    std::string note;
    tiff::TiffLayout layout = readableLayout(file, structure, options, note);
    if (!note.empty())
      return std::nullopt;  // salvaged: read() reads what is left, with its note
    if (layout.frames <= 1)
      return std::nullopt;
    tiff::checkLayout(file, layout);
    tiff::checkFirstPageClaim(file, layout);
    for (std::size_t t = 0; t < layout.frames; ++t) {
      if (!tiff::frameLayout(layout, t))
        return std::nullopt;
    }
    const Extent e = layout.extent;
    // Two time points are always kept: they must fit.
    checkedByteCount(path, {e.x, e.y, e.z, layout.channels, 2, bytesPerVoxel(layout.type)},
                     options);
    std::vector<ChannelInfo> infos = tiff::channelNames(layout);
    const FrameShape shape{layout.type, e, layout.spacing, layout.unit, layout.channels};
    const std::string flavour = layout.flavour;
    const std::size_t frames = layout.frames;
    auto source = std::make_shared<TiffFrames>(path, std::move(layout), options);
    Dataset dataset = Dataset::streamed(std::move(infos), frames, shape, source, budget);
    dataset.setReader(flavour);
    dataset.setSource(path.string());
    return dataset;
  }
  std::optional<SlabSeries> openSlabs(const std::filesystem::path& path,
                                      const ReadOptions& options) const override {
    const tiff::TiffStructure structure = tiff::scanStructure(path);
    tiff::TiffFile file(path, "rm");
    SlabSeries series;
    std::string note;
    tiff::TiffLayout layout = readableLayout(file, structure, options, note);
    if (!note.empty())
      series.notes.push_back(note);
    tiff::checkLayout(file, layout);
    tiff::checkFirstPageClaim(file, layout);
    series.shape = {layout.type, layout.extent, layout.spacing, layout.unit, layout.channels};
    series.frames = layout.frames;
    series.channels = tiff::channelNames(layout);
    series.source = path.string();
    series.reader = layout.flavour;
    series.slabs = std::make_shared<TiffSlabs>(path, std::move(layout), options);
    return series;
  }
};

}  // namespace

std::unique_ptr<Reader> makeTiffReader() {
  return std::make_unique<TiffReader>();
}

}  // namespace fluxel

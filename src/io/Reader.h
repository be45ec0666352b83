#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/BrickSource.h"
#include "core/Dataset.h"
#include "core/SlabSource.h"
#include "io/ReadOptions.h"

namespace fluxel {

// What a reader is shown to decide whether it can read a source: the path,
// whether it is a folder, and the first bytes of a file.
struct ProbeInput {
  std::filesystem::path path;
  bool isDirectory = false;
  std::span<const std::byte> head;  // up to 512 bytes; empty for folders
};

// One image of a file that holds several: a CZI scene, a LIF image, an ND2
// stage position, an OME-Zarr series (bioformats2raw) or well field. What
// `fluxel info` lists and the viewer offers before reading any voxels.
struct SeriesInfo {
  std::string name;
  Extent extent;  // of the full resolution, after stitching tiles
  std::size_t frames = 1;
  VoxelType type = VoxelType::UInt8;
  glm::dvec3 spacing{1.0};
  std::string unit;
  std::vector<ChannelInfo> channels;
  std::size_t tiles = 1;       // mosaic tiles placed into each plane
  std::vector<Extent> levels;  // resolution levels, finest first; one without a pyramid
  // What the reader made of the file that a user should know: "the λ axis
  // (20 emission steps) is read as channels", "z descends: planes reversed".
  std::vector<std::string> notes;
};

// One file format. Readers are stateless; the registry owns one of each.
class Reader {
 public:
  virtual ~Reader() = default;
  virtual std::string_view name() const = 0;
  // True when this reader recognises the content (not only the extension).
  virtual bool probe(const ProbeInput& input) const = 0;
  // Reads the whole dataset, or throws fluxel::Error naming the file.
  // The series of `options.series` (the first when unset) and, for a
  // pyramid, the level of `options.level`.
  virtual Dataset read(const std::filesystem::path& path, const ReadOptions& options) const = 0;
  // True when read() opens the readable part of a truncated file with
  // ReadOptions::salvage; others refuse such files even then.
  virtual bool canSalvage() const { return false; }
  // The series the file holds, read from its metadata alone. Empty for
  // formats of one image per file (TIFF, NRRD), whose read() says the rest.
  virtual std::vector<SeriesInfo> listSeries(const std::filesystem::path& path,
                                             const ReadOptions& options) const {
    (void)path;
    (void)options;
    return {};
  }
  // Opens a time series streamed (Dataset::streamed): its header now, its
  // time points as they are shown, with `budget` bytes for them. Nullopt
  // when the file holds one time point or this reader cannot read one
  // alone (then read() reads the whole).
  virtual std::optional<Dataset> openStreamed(const std::filesystem::path& path,
                                              const ReadOptions& options,
                                              std::size_t budget) const {
    (void)path;
    (void)options;
    (void)budget;
    return std::nullopt;
  }
  // Opens the series for reading in z slabs (fluxel convert): its header
  // now, its planes as they are asked for. Nullopt when this reader cannot
  // read planes alone (openSlabSeries then reads the whole).
  virtual std::optional<SlabSeries> openSlabs(const std::filesystem::path& path,
                                              const ReadOptions& options) const {
    (void)path;
    (void)options;
    return std::nullopt;
  }
  // Opens a pyramid for reading brick by brick (core/BrickSource.h): its
  // levels now, its bricks as they are asked for. Null when this reader
  // reads no pyramids.
  virtual std::shared_ptr<const BrickSource> openBricks(const std::filesystem::path& path,
                                                        const ReadOptions& options) const {
    (void)path;
    (void)options;
    return nullptr;
  }
};

// The index `options.series` picks among the series of `file`, named by
// `names`: 0 when unset. Error(InvalidArgument) naming the file and listing
// the series when it is past the last.
std::size_t chooseSeries(const std::filesystem::path& file, const ReadOptions& options,
                         const std::vector<std::string>& names);

// The resolution level `options.level` picks among a pyramid's levels whose
// voxels take `levelBytes` (finest first), or when unset the finest that fits
// `options.memoryLimit` (0: the memory available). Error(InvalidArgument)
// for a level past the last, Error(TooLarge) when not even the coarsest fits.
// With `levelSides` (each level's larger xy side, in voxels) and a detail
// to draw at (ReadOptions::detailPixels, else defaultDetailPixels()), the
// coarsest level that fits and still has a side of that many voxels; a
// level to draw fits in a quarter of the limit where one does (the
// renderers' copies take the rest), else in all of it.
std::size_t chooseLevel(const std::filesystem::path& file, const ReadOptions& options,
                        const std::vector<std::size_t>& levelBytes,
                        const std::vector<std::size_t>& levelSides = {});

// The detail pyramids open at when ReadOptions::detailPixels is 0: the
// output's side for the command line, the screen's for the viewer; 0
// (the default) for none.
std::size_t defaultDetailPixels();
void setDefaultDetailPixels(std::size_t pixels);

}  // namespace fluxel

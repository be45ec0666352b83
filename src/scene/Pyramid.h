#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/SlabSource.h"
#include "io/zarr/ZarrWriter.h"
#include "process/Downsample.h"
#include "process/Task.h"

namespace fluxel {

// How a series becomes a multiscale OME-Zarr store (fluxel convert).
struct PyramidOptions {
  std::array<std::uint64_t, 3> chunks{64, 64, 64};  // z, y, x
  zarr::WriteCodec codec;
  Reduction reduction = Reduction::Mean;
  // Levels written, level 0 included; unset: until x and y fit in one chunk.
  std::optional<std::size_t> levels;
  unsigned threads = 0;  // 0: one per core
  bool overwrite = false;
  // The memory the slabs may take: 0 for defaultMemoryLimit() (--memory-
  // limit), else the memory available.
  std::size_t memoryLimit = 0;
};

// One level of a pyramid: its size and spacing, and whether z was halved
// to make it from the one before.
struct PyramidLevel {
  Extent extent;
  glm::dvec3 spacing{1.0};
  bool halvedZ = false;
};

// The levels for a series of `extent` and `spacing`: each halves x and y,
// and z while z is not coarser than x and y, until x and y fit in one chunk
// (or `levels` are made, or the level is one voxel). Each level's spacing
// is the one before's times exactly 2 (1 along an unhalved z), as NGFF
// readers place levels by their scale.
std::vector<PyramidLevel> planPyramid(const Extent& extent, const glm::dvec3& spacing,
                                      const PyramidOptions& options);

struct PyramidReport {
  std::vector<PyramidLevel> levels;
  std::uint64_t bytesIn = 0;   // the series' voxels, uncompressed
  std::uint64_t bytesOut = 0;  // the chunks, as stored
  double seconds = 0.0;
  bool readAhead = false;  // the next slab was read while one was written
};

// Writes `series` to `out` as an NGFF 0.4 image (Zarr v2): axes (t,) c, z,
// y, x; a level per planPyramid; channel names, colours and display ranges
// as omero metadata; spacing as each level's scale. The series is read slab
// by slab (a chunk's depth at a time) and each level is made from the one
// before as the slabs pass, so memory stays at a few slabs whatever the
// series' size: about 2.5 slabs of level 0 with the next slab read while
// one is written, which is done where that takes at most half the memory
// limit, else 1.75 slabs; a series whose slabs need more than the limit is
// refused (Error TooLarge, naming a chunk depth that fits) before anything
// is read. The store is built beside `out` ("NAME.partial") and
// renamed when complete, so an interrupted conversion leaves nothing that
// looks like one; `out` must not exist unless `overwrite`. Reports
// progress to `task` and throws Cancelled when it is cancelled (the partial
// store removed).
PyramidReport writePyramid(const SlabSeries& series, const std::filesystem::path& out,
                           const PyramidOptions& options, TaskSpan task = {});

}  // namespace fluxel

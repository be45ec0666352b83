#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <string>

#include <glm/vec3.hpp>

namespace fluxel {

struct ReadOptions {
  // Replaces the voxel size read from the file (the user knows better, or the
  // file has none). The unit replaces the file's when set.
  std::optional<glm::dvec3> spacing;
  std::optional<std::string> unit;
  // Upper bound on the bytes a reader may allocate; 0 means "what the system
  // reports as available".
  std::size_t memoryLimit = 0;
  // A time series may be streamed (core/Dataset.h): read one time point at
  // a time, as it is shown, keeping at most `frameBudget` bytes of time
  // points (0: defaultFrameBudget() of io/MemoryBudget.h; never fewer than two time
  // points). Readers that cannot read a time point alone read the whole.
  bool streamFrames = false;
  std::size_t frameBudget = 0;
  // Which image of a file holding several (Reader::listSeries), counted from
  // 0; unset: the first. A file of one image takes only 0.
  std::optional<std::size_t> series;
  // Which resolution level of a pyramid, 0 the finest; unset: the finest
  // whose voxels fit `memoryLimit` (the memory available), or with a detail
  // to draw at, the coarsest of those that still has it (see detailPixels).
  std::optional<std::size_t> level;
  // The side in pixels of the picture the data are drawn into (0: the
  // process's default, setDefaultDetailPixels in io/ReaderRegistry.h; none
  // when that is 0 too). A pyramid then opens at the coarsest level whose
  // larger xy side has at least that many voxels (a voxel per pixel or
  // finer when the data fill the picture) among those that fit.
  std::size_t detailPixels = 0;
  // A file that ends before the data it declares (a cut copy, an interrupted
  // transfer) is an Error(Truncated) by default. With `salvage`, readers that
  // can salvage (TIFF dialects, raw NRRD) open what is readable instead: the
  // leading complete time points, or with less than one, the leading complete
  // z planes of the first; the dataset's notes() say what was dropped. Other
  // readers still refuse.
  bool salvage = false;
  // Threads decoding pages; 0 = one per core.
  unsigned threads = 0;
  // Called with the fraction of planes read so far, from one thread at a
  // time; returning false stops the read, which then throws
  // Error(Cancelled). TIFF readers report per plane; others once at the end.
  std::function<bool(double fraction)> progress;
};

}  // namespace fluxel

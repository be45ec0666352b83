#pragma once

#include <cstddef>
#include <optional>

#include "core/Dataset.h"
#include "core/Volume.h"
#include "process/Task.h"

namespace fluxel {

// The instruction sets the median filter has code for (x86-64; elsewhere
// only Baseline, which the compiler maps to the platform's vectors).
enum class MedianSimd { Baseline, Avx2, Avx512 };  // SSE2; x86-64-v3; x86-64-v4

// Whether this CPU runs `simd`, and the best one it runs.
bool simdSupported(MedianSimd simd);
MedianSimd bestMedianSimd();

// A (2·radius+1)² × (2·zRadius+1) neighbourhood: radius 1 is 3×3 in x and y,
// radius 2 is 5×5. z has its own radius because confocal z spacing is often
// 2–10× the xy spacing, so a cube in voxels would reach far in z.
struct MedianOptions {
  std::size_t radius = 1;              // 1 or 2
  std::optional<std::size_t> zRadius;  // 0..2; unset = radius (a cube)
  unsigned threads = 0;                // 0 = all hardware threads
  // For tests and benchmarks: the code path to use; unset = bestMedianSimd().
  // The result is the same whichever path runs.
  std::optional<MedianSimd> simd;
};

// The median of each voxel's neighbourhood, as a new volume of the same type,
// extent, spacing and unit; the input is left as it is. Exact: every output
// voxel is one of its neighbours' values, the middle one once sorted.
//
// Edges replicate the nearest voxel (coordinates are clamped into the
// volume), so the window always holds the same number of values and border
// voxels are neither darkened nor shifted: the same as
// scipy.ndimage.median_filter(mode="nearest"). Float NaNs have no order; a
// window that holds one gets an unspecified value from that window.
//
// Throws Error(InvalidArgument) for a radius outside 1..2 or a z radius
// outside 0..2, Error(Unsupported) for a `simd` this CPU lacks, and
// Cancelled when the task is cancelled.
Volume medianFilter(const Volume& volume, const MedianOptions& options = {}, TaskSpan task = {});

// Filters every volume of the dataset, or only those of `channel` (the other
// channels are copied), into a new dataset with the same channels, names,
// colours and source. Throws Error(InvalidArgument) for a channel that does
// not exist, and like the volume version.
Dataset medianFilter(const Dataset& dataset, const MedianOptions& options,
                     std::optional<std::size_t> channel = {}, TaskSpan task = {});

}  // namespace fluxel

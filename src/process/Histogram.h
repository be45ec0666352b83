#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/Volume.h"
#include "process/Binning.h"
#include "process/Task.h"

namespace fluxel {

// The smallest and largest voxel value; non-finite float voxels (NaN, ±inf)
// are skipped. {0, 0} for an empty volume or one without finite values.
ValueRange valueRange(const Volume& volume, unsigned threads = 0, TaskSpan task = {});

// Voxel counts over the intensity axis (intensityEdges): counts[i] voxels
// have edges[i] <= v < edges[i + 1], the last bin including its right edge,
// as numpy.histogram(v, bins=edges) counts them. Every finite voxel is in one
// bin, so the counts add up to the number of (finite) voxels.
struct Histogram1D {
  ValueRange range;
  std::vector<double> edges;          // kHistogramBins + 1
  std::vector<std::uint64_t> counts;  // kHistogramBins
  std::uint64_t total() const;
};

Histogram1D histogram(const Volume& volume, unsigned threads = 0, TaskSpan task = {});

// For uint8 and uint16 volumes: how many voxels hold each value (256 or
// 65536 counts). Throws Error(InvalidArgument) for float32.
std::vector<std::uint64_t> valueCounts(const Volume& volume, unsigned threads = 0,
                                       TaskSpan task = {});

// The joint histogram of intensity and normalized gradient magnitude that
// the transfer-function panel is read against: voxels binned by their value
// (intensityEdges) and by g = min(1, |∇v| · gradientFactor) over
// gradientEdges = linspace(0, 1, 257) (see gradientNormalization()). The
// same counts as numpy.histogram2d(v, g, bins=[intensityEdges,
// gradientEdges]), transposed: gradient rows, intensity fastest.
struct Histogram2D {
  ValueRange range;
  std::vector<double> intensityEdges;  // kHistogramBins + 1
  std::vector<double> gradientEdges;   // kHistogramBins + 1, 0 to 1
  double gradientFactor = 0.0;
  std::vector<std::uint64_t> counts;  // [gradientBin * kHistogramBins + intensityBin]

  std::uint64_t at(std::size_t intensityBin, std::size_t gradientBin) const {
    return counts[gradientBin * kHistogramBins + intensityBin];
  }
  std::uint64_t total() const;
  // Summed over the gradient: the 1D intensity histogram.
  Histogram1D intensityHistogram() const;
};

// `keep`, when given (an 8-bit volume of the same extent), leaves out the
// voxels where it is 0: the histogram of what culling leaves. The value
// range (and so the bins) stays the whole volume's.
Histogram2D histogram2D(const Volume& volume, unsigned threads = 0, TaskSpan task = {},
                        const Volume* keep = nullptr);

}  // namespace fluxel

#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "core/VoxelType.h"

namespace fluxel {

// The number of bins of every histogram axis.
constexpr std::size_t kHistogramBins = 256;

// The smallest and largest voxel value.
struct ValueRange {
  double min = 0.0, max = 0.0;
};

// bins + 1 evenly spaced edges from lo to hi, computed exactly as
// numpy.linspace(lo, hi, bins + 1) computes them (i · step + lo, the last
// one set to hi), so that counts match numpy's to the voxel.
std::vector<double> linspaceEdges(double lo, double hi, std::size_t bins);

// The edges of the intensity axis: for uint8 0, 1, ..., 256 (one value a
// bin); for uint16 and float32 kHistogramBins bins from the channel's
// minimum to its maximum, or from min − 0.5 to max + 0.5 when all voxels are
// equal (numpy's rule).
std::vector<double> intensityEdges(VoxelType type, ValueRange range);

// The span of values that normalizations refer to: 0..255 for uint8 (the
// type's range, as the renderer sees it), the channel's min..max otherwise.
double valueSpan(VoxelType type, ValueRange range);

// Finds the bin of a value among sorted edges with numpy.histogram's rule:
// bin i holds edges[i] <= v < edges[i + 1], the last bin also its right
// edge, and values outside (or NaN) belong to none. Guesses from the even
// spacing and corrects against the edges themselves, so the answer is the
// edges' even where the arithmetic rounds the other way.
class BinLocator {
 public:
  explicit BinLocator(std::span<const double> edges)
      : edges_(edges),
        bins_(edges.size() - 1),
        scale_(static_cast<double>(bins_) / (edges.back() - edges.front())) {}

  // The bin index, or -1 when v is outside [edges.front(), edges.back()].
  std::ptrdiff_t operator()(double v) const {
    if (!(v >= edges_[0] && v <= edges_[bins_]))
      return -1;
    const double guess = (v - edges_[0]) * scale_;
    std::size_t k =
        guess < static_cast<double>(bins_) ? static_cast<std::size_t>(guess) : bins_ - 1;
    while (k > 0 && v < edges_[k])
      --k;
    while (k + 1 < bins_ && v >= edges_[k + 1])
      ++k;
    return static_cast<std::ptrdiff_t>(k);
  }

 private:
  std::span<const double> edges_;
  std::size_t bins_;
  double scale_;
};

}  // namespace fluxel

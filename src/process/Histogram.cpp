#include "process/Histogram.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "core/Error.h"
#include "process/Gradient.h"
#include "process/GradientRow.h"
#include "process/ParallelAccumulate.h"

namespace fluxel {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Rows (y, z) per block: about 64 K voxels, well under a millisecond.
std::size_t rowGrain(const Extent& e) {
  return std::max<std::size_t>(1, 65536 / std::max<std::size_t>(e.x, 1));
}

template <typename T>
bool finite(T v) {
  if constexpr (std::is_floating_point_v<T>) {
    return std::isfinite(v);
  } else {
    return true;
  }
}

}  // namespace

std::vector<double> linspaceEdges(double lo, double hi, std::size_t bins) {
  std::vector<double> edges(bins + 1);
  const double step = (hi - lo) / static_cast<double>(bins);
  for (std::size_t i = 0; i < bins; ++i)
    edges[i] = static_cast<double>(i) * step + lo;
  edges[bins] = hi;
  return edges;
}

std::vector<double> intensityEdges(VoxelType type, ValueRange range) {
  if (type == VoxelType::UInt8)
    return linspaceEdges(0.0, 256.0, kHistogramBins);
  if (range.min == range.max)
    return linspaceEdges(range.min - 0.5, range.max + 0.5, kHistogramBins);
  return linspaceEdges(range.min, range.max, kHistogramBins);
}

double valueSpan(VoxelType type, ValueRange range) {
  return type == VoxelType::UInt8 ? 255.0 : range.max - range.min;
}

ValueRange valueRange(const Volume& volume, unsigned threads, TaskSpan task) {
  const Extent e = volume.extent();
  const std::size_t rows = e.y * e.z;
  const std::size_t grain = rowGrain(e);
  TaskSteps steps(task, (rows + grain - 1) / grain);
  using MinMax = std::pair<double, double>;
  const std::vector<MinMax> parts = visitVoxelType(volume.type(), [&](auto tag) {
    using T = decltype(tag);
    const T* data = volume.voxels<T>().data();
    return parallelAccumulate(
        0, rows, grain, threads,
        [] {
          return MinMax{kInf, -kInf};
        },
        [&](MinMax& m, std::size_t lo, std::size_t hi) {
          steps.begin();
          T mn = std::numeric_limits<T>::max(), mx = std::numeric_limits<T>::lowest();
          bool any = false;
          for (std::size_t i = lo * e.x; i < hi * e.x; ++i) {
            if (!finite(data[i]))
              continue;
            mn = std::min(mn, data[i]);
            mx = std::max(mx, data[i]);
            any = true;
          }
          if (any) {
            m.first = std::min(m.first, static_cast<double>(mn));
            m.second = std::max(m.second, static_cast<double>(mx));
          }
          steps.finish();
        });
  });
  ValueRange range{kInf, -kInf};
  for (const MinMax& m : parts) {
    range.min = std::min(range.min, m.first);
    range.max = std::max(range.max, m.second);
  }
  task.report(1.0);
  return range.min <= range.max ? range : ValueRange{};
}

std::uint64_t Histogram1D::total() const {
  return std::accumulate(counts.begin(), counts.end(), std::uint64_t{0});
}

std::uint64_t Histogram2D::total() const {
  return std::accumulate(counts.begin(), counts.end(), std::uint64_t{0});
}

Histogram1D Histogram2D::intensityHistogram() const {
  Histogram1D h{range, intensityEdges, std::vector<std::uint64_t>(kHistogramBins, 0)};
  for (std::size_t g = 0; g < kHistogramBins; ++g) {
    for (std::size_t i = 0; i < kHistogramBins; ++i)
      h.counts[i] += at(i, g);
  }
  return h;
}

std::vector<std::uint64_t> valueCounts(const Volume& volume, unsigned threads, TaskSpan task) {
  if (volume.type() == VoxelType::Float32) {
    throw Error(ErrorCode::InvalidArgument, "value counts are for integer volumes, not float32");
  }
  const Extent e = volume.extent();
  const std::size_t rows = e.y * e.z;
  const std::size_t grain = rowGrain(e);
  const std::size_t values = volume.type() == VoxelType::UInt8 ? 256 : 65536;
  TaskSteps steps(task, (rows + grain - 1) / grain);
  std::vector<std::uint64_t> counts(values, 0);
  visitVoxelType(volume.type(), [&](auto tag) {
    using T = decltype(tag);
    if constexpr (!std::is_floating_point_v<T>) {
      const T* data = volume.voxels<T>().data();
      const auto parts = parallelAccumulate(
          0, rows, grain, threads, [&] { return std::vector<std::uint64_t>(values, 0); },
          [&](std::vector<std::uint64_t>& part, std::size_t lo, std::size_t hi) {
            steps.begin();
            for (std::size_t i = lo * e.x; i < hi * e.x; ++i)
              ++part[data[i]];
            steps.finish();
          });
      for (const auto& part : parts) {
        for (std::size_t v = 0; v < values; ++v)
          counts[v] += part[v];
      }
    }
  });
  task.report(1.0);
  return counts;
}

Histogram1D histogram(const Volume& volume, unsigned threads, TaskSpan task) {
  Histogram1D h;
  h.counts.assign(kHistogramBins, 0);
  if (volume.type() != VoxelType::Float32) {
    // Count each value once, then put the values in bins: the same rule as
    // binning every voxel, for a fraction of the work.
    const std::vector<std::uint64_t> values = valueCounts(volume, threads, task);
    const auto first = std::find_if(values.begin(), values.end(), [](auto c) { return c > 0; });
    const auto last = std::find_if(values.rbegin(), values.rend(), [](auto c) { return c > 0; });
    if (first != values.end()) {
      h.range = {static_cast<double>(first - values.begin()),
                 static_cast<double>(values.rend() - last - 1)};
    }
    h.edges = intensityEdges(volume.type(), h.range);
    const BinLocator bin(h.edges);
    for (std::size_t v = 0; v < values.size(); ++v) {
      const std::ptrdiff_t b = values[v] > 0 ? bin(static_cast<double>(v)) : -1;
      if (b >= 0)
        h.counts[static_cast<std::size_t>(b)] += values[v];
    }
    return h;
  }
  h.range = valueRange(volume, threads, task.part(0, 0.5));
  h.edges = intensityEdges(volume.type(), h.range);
  const Extent e = volume.extent();
  const std::size_t rows = e.y * e.z;
  const std::size_t grain = rowGrain(e);
  TaskSteps steps(task.part(0.5, 1.0), (rows + grain - 1) / grain);
  const BinLocator bin(h.edges);
  const float* data = volume.voxels<float>().data();
  const auto parts = parallelAccumulate(
      0, rows, grain, threads, [] { return std::vector<std::uint64_t>(kHistogramBins, 0); },
      [&](std::vector<std::uint64_t>& counts, std::size_t lo, std::size_t hi) {
        steps.begin();
        for (std::size_t i = lo * e.x; i < hi * e.x; ++i) {
          const std::ptrdiff_t b = bin(static_cast<double>(data[i]));
          if (b >= 0)
            ++counts[static_cast<std::size_t>(b)];
        }
        steps.finish();
      });
  for (const auto& counts : parts) {
    for (std::size_t i = 0; i < kHistogramBins; ++i)
      h.counts[i] += counts[i];
  }
  task.report(1.0);
  return h;
}

Histogram2D histogram2D(const Volume& volume, unsigned threads, TaskSpan task, const Volume* keep) {
  if (keep && (keep->type() != VoxelType::UInt8 || !(keep->extent() == volume.extent())))
    throw Error(ErrorCode::InvalidArgument,
                "a histogram's mask must be an 8-bit volume of the volume's extent");
  const std::uint8_t* kept = keep ? keep->voxels<std::uint8_t>().data() : nullptr;
  Histogram2D h;
  const bool scan = volume.voxelCount() > 0;
  h.range = scan ? valueRange(volume, threads, task.part(0, 0.2)) : ValueRange{};
  h.intensityEdges = intensityEdges(volume.type(), h.range);
  h.gradientEdges = linspaceEdges(0.0, 1.0, kHistogramBins);
  h.gradientFactor = gradientNormalization(volume.type(), h.range, volume.spacing());
  h.counts.assign(kHistogramBins * kHistogramBins, 0);
  const Extent e = volume.extent();
  const std::size_t rows = e.y * e.z;
  const std::size_t grain = rowGrain(e);
  TaskSteps steps(task.part(0.2, 1.0), (rows + grain - 1) / grain);
  const BinLocator intensityBin(h.intensityEdges), gradientBin(h.gradientEdges);
  // Integer values: the intensity bin of every possible value, found once.
  std::vector<std::int16_t> binOf;
  if (volume.type() != VoxelType::Float32) {
    binOf.resize(volume.type() == VoxelType::UInt8 ? 256 : 65536);
    for (std::size_t v = 0; v < binOf.size(); ++v) {
      binOf[v] = static_cast<std::int16_t>(intensityBin(static_cast<double>(v)));
    }
  }
  struct Partial {
    std::vector<std::uint64_t> counts;
    std::vector<double> gradient;  // of one row
  };
  const auto parts = visitVoxelType(volume.type(), [&](auto tag) {
    using T = decltype(tag);
    const T* data = volume.voxels<T>().data();
    return parallelAccumulate(
        0, rows, grain, threads,
        [&] {
          return Partial{std::vector<std::uint64_t>(kHistogramBins * kHistogramBins, 0),
                         std::vector<double>(e.x)};
        },
        [&](Partial& p, std::size_t lo, std::size_t hi) {
          steps.begin();
          for (std::size_t r = lo; r < hi; ++r) {
            const std::size_t y = r % e.y, z = r / e.y;
            gradient::magnitudeRow(data, e, volume.spacing(), y, z, p.gradient.data());
            const T* row = data + r * e.x;
            for (std::size_t x = 0; x < e.x; ++x) {
              if (kept && kept[r * e.x + x] == 0)
                continue;
              std::ptrdiff_t i = 0;
              if constexpr (std::is_floating_point_v<T>) {
                i = intensityBin(static_cast<double>(row[x]));
              } else {
                i = binOf[row[x]];
              }
              const std::ptrdiff_t g = gradientBin(std::min(1.0, p.gradient[x] * h.gradientFactor));
              if (i >= 0 && g >= 0) {
                ++p.counts[static_cast<std::size_t>(g) * kHistogramBins +
                           static_cast<std::size_t>(i)];
              }
            }
          }
          steps.finish();
        });
  });
  for (const Partial& p : parts) {
    for (std::size_t i = 0; i < h.counts.size(); ++i)
      h.counts[i] += p.counts[i];
  }
  task.report(1.0);
  return h;
}

}  // namespace fluxel

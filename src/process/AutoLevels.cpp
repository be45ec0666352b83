#include "process/AutoLevels.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <vector>

#include "process/Histogram.h"
#include "process/ParallelAccumulate.h"

namespace fluxel {

namespace {

// Counts over bins of equal width: bin i holds [base + i·width,
// base + (i + 1)·width). Integer values v sit in the middle of theirs, so
// that the interpolated percentiles of quantized noise come out right.
struct FineHistogram {
  std::vector<std::uint64_t> counts;
  double base = 0.0, width = 1.0;
  double total = 0.0;

  double lowerEdge(double bin) const { return base + bin * width; }

  // The value below which `mass` voxels lie, interpolated within its bin.
  double valueAtMass(double mass) const {
    double below = 0.0;
    for (std::size_t i = 0; i < counts.size(); ++i) {
      const auto c = static_cast<double>(counts[i]);
      if (c > 0.0 && below + c >= mass) {
        return lowerEdge(static_cast<double>(i) + std::clamp((mass - below) / c, 0.0, 1.0));
      }
      below += c;
    }
    return lowerEdge(static_cast<double>(counts.size()));
  }

  // The number of voxels below value v, interpolated within its bin.
  double massBelow(double v) const {
    const double position = (v - base) / width;
    double below = 0.0;
    for (std::size_t i = 0; i < counts.size(); ++i) {
      const auto c = static_cast<double>(counts[i]);
      if (position < static_cast<double>(i + 1)) {
        return below + c * std::clamp(position - static_cast<double>(i), 0.0, 1.0);
      }
      below += c;
    }
    return below;
  }
};

constexpr std::size_t kFloatBins = 4096;

FineHistogram fineHistogram(const Volume& volume, unsigned threads, TaskSpan task) {
  FineHistogram h;
  if (volume.type() != VoxelType::Float32) {
    h.base = -0.5;
    h.counts = valueCounts(volume, threads, task);
  } else {
    const ValueRange range = valueRange(volume, threads, task.part(0, 0.3));
    h.base = range.min;
    h.width = range.max > range.min ? (range.max - range.min) / kFloatBins : 1.0;
    const Extent e = volume.extent();
    const std::size_t rows = e.y * e.z;
    const std::size_t grain = std::max<std::size_t>(1, 65536 / std::max<std::size_t>(e.x, 1));
    TaskSteps steps(task.part(0.3, 1.0), (rows + grain - 1) / grain);
    const float* data = volume.voxels<float>().data();
    const auto parts = parallelAccumulate(
        0, rows, grain, threads, [] { return std::vector<std::uint64_t>(kFloatBins, 0); },
        [&](std::vector<std::uint64_t>& counts, std::size_t lo, std::size_t hi) {
          steps.begin();
          for (std::size_t i = lo * e.x; i < hi * e.x; ++i) {
            if (!std::isfinite(data[i]))
              continue;
            const double b = (static_cast<double>(data[i]) - h.base) / h.width;
            ++counts[std::min(kFloatBins - 1, static_cast<std::size_t>(std::max(b, 0.0)))];
          }
          steps.finish();
        });
    h.counts.assign(kFloatBins, 0);
    for (const auto& counts : parts) {
      for (std::size_t i = 0; i < kFloatBins; ++i)
        h.counts[i] += counts[i];
    }
  }
  h.total =
      static_cast<double>(std::accumulate(h.counts.begin(), h.counts.end(), std::uint64_t{0}));
  return h;
}

}  // namespace

AutoLevels autoLevels(const Volume& volume, const AutoLevelsOptions& options, TaskSpan task) {
  const FineHistogram h = fineHistogram(volume, options.threads, task);
  AutoLevels levels;
  if (h.total == 0.0) {
    task.report(1.0);
    return levels;
  }
  const auto& c = h.counts;
  const std::size_t first = static_cast<std::size_t>(
      std::find_if(c.begin(), c.end(), [](auto n) { return n > 0; }) - c.begin());
  const std::size_t last =
      c.size() - 1 -
      static_cast<std::size_t>(std::find_if(c.rbegin(), c.rend(), [](auto n) { return n > 0; }) -
                               c.rbegin());
  const auto medianBin =
      static_cast<std::size_t>(std::floor((h.valueAtMass(0.5 * h.total) - h.base) / h.width));
  const std::size_t top = std::clamp(medianBin, first, last);
  const auto peak = static_cast<std::size_t>(
      std::max_element(c.begin() + first, c.begin() + top + 1) - c.begin());

  if (peak > first) {
    const double below = h.massBelow(h.lowerEdge(static_cast<double>(peak) + 0.5));
    const double oneSigma = h.valueAtMass(below * 0.3173);
    const double twoSigma = h.valueAtMass(below * 0.0455);
    levels.noise = oneSigma - twoSigma;
    levels.background = oneSigma + levels.noise;
  } else {
    // Clipped: walk up the peak's upper side to half its height (for the
    // bin just above the peak, as the peak bin also holds the clipped tail).
    levels.background = h.lowerEdge(static_cast<double>(peak) + 0.5);
    const std::size_t next = std::min(peak + 1, last);
    std::size_t j = next;
    while (j < last && 2 * c[j] > c[next])
      ++j;
    levels.noise = static_cast<double>(j - peak) * h.width / 1.1774;
  }
  levels.low = levels.background + options.noiseSigmas * levels.noise;

  const double aboveLow = h.total - h.massBelow(levels.low);
  const double maxValue =
      h.lowerEdge(static_cast<double>(last) + (volume.type() == VoxelType::Float32 ? 1.0 : 0.5));
  levels.high = aboveLow > 0.0
                    ? h.valueAtMass(h.total - aboveLow * (1.0 - options.highPercentile / 100.0))
                    : maxValue;
  levels.high = std::max(levels.high, levels.low + h.width);
  task.report(1.0);
  return levels;
}

}  // namespace fluxel

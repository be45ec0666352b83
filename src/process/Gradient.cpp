#include "process/Gradient.h"

#include <algorithm>
#include <vector>

#include "process/GradientRow.h"
#include "process/Histogram.h"
#include "process/ParallelAccumulate.h"

namespace fluxel {

double gradientNormalization(VoxelType type, ValueRange range, const glm::dvec3& spacing) {
  const double span = valueSpan(type, range);
  if (!(span > 0.0))
    return 0.0;
  return std::min({spacing.x, spacing.y, spacing.z}) / span;
}

Volume gradientMagnitude(const Volume& volume, const GradientOptions& options, TaskSpan task) {
  const Extent e = volume.extent();
  Volume out = Volume::allocate(VoxelType::Float32, e);
  out.setSpacing(volume.spacing());
  out.setUnit(volume.unit());
  double factor = 1.0;
  TaskSpan rows = task;
  if (options.normalized && volume.voxelCount() > 0) {
    factor = gradientNormalization(
        volume.type(), valueRange(volume, options.threads, task.part(0, 0.2)), volume.spacing());
    rows = task.part(0.2, 1.0);
  }
  const std::size_t count = e.y * e.z;
  const std::size_t grain = std::max<std::size_t>(1, 65536 / std::max<std::size_t>(e.x, 1));
  TaskSteps steps(rows, (count + grain - 1) / grain);
  float* dst = out.voxels<float>().data();
  visitVoxelType(volume.type(), [&](auto tag) {
    using T = decltype(tag);
    const T* src = volume.voxels<T>().data();
    parallelAccumulate(
        0, count, grain, options.threads, [&] { return std::vector<double>(e.x); },
        [&](std::vector<double>& g, std::size_t lo, std::size_t hi) {
          steps.begin();
          for (std::size_t r = lo; r < hi; ++r) {
            gradient::magnitudeRow(src, e, volume.spacing(), r % e.y, r / e.y, g.data());
            float* row = dst + r * e.x;
            for (std::size_t x = 0; x < e.x; ++x) {
              const double v = options.normalized ? std::min(1.0, g[x] * factor) : g[x];
              row[x] = static_cast<float>(v);
            }
          }
          steps.finish();
        });
  });
  task.report(1.0);
  return out;
}

}  // namespace fluxel

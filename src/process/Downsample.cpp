#include "process/Downsample.h"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "core/Parallel.h"

namespace fluxel {
namespace {

// The most frequent of n values (the smallest of those tied).
template <typename T>
T modeOf(T* values, int n) {
  std::sort(values, values + n);
  T best = values[0];
  int bestCount = 0;
  for (int i = 0; i < n;) {
    int j = i;
    while (j < n && values[j] == values[i])
      ++j;
    if (j - i > bestCount) {
      bestCount = j - i;
      best = values[i];
    }
    i = j;
  }
  return best;
}

}  // namespace

Volume downsample(const Volume& source, Reduction reduction, bool halveZ, unsigned threads) {
  const Extent in = source.extent();
  auto half = [](std::size_t n) { return (n + 1) / 2; };
  const Extent out{half(in.x), half(in.y), halveZ ? half(in.z) : in.z};
  Volume result = Volume::allocate(source.type(), out);
  const glm::dvec3 grow(static_cast<double>(in.x) / static_cast<double>(out.x),
                        static_cast<double>(in.y) / static_cast<double>(out.y),
                        static_cast<double>(in.z) / static_cast<double>(out.z));
  result.setSpacing(source.spacing() * grow);
  result.setUnit(source.unit());
  visitVoxelType(source.type(), [&](auto tag) {
    using T = decltype(tag);
    const T* src = source.voxels<T>().data();
    T* dst = result.voxels<T>().data();
    parallelFor(0, out.z, threads, [&](std::size_t z) {
      const std::size_t z0 = halveZ ? 2 * z : z, z1 = halveZ ? std::min(z0 + 1, in.z - 1) : z0;
      for (std::size_t y = 0; y < out.y; ++y) {
        const std::size_t y0 = 2 * y, y1 = std::min(y0 + 1, in.y - 1);
        const T* rows[4] = {src + (z0 * in.y + y0) * in.x, src + (z0 * in.y + y1) * in.x,
                            src + (z1 * in.y + y0) * in.x, src + (z1 * in.y + y1) * in.x};
        const int rowCount = halveZ ? 4 : 2;
        // Voxels counted twice where an odd axis ends: the mean of fewer.
        T* line = dst + (z * out.y + y) * out.x;
        for (std::size_t x = 0; x < out.x; ++x) {
          const std::size_t x0 = 2 * x, x1 = std::min(x0 + 1, in.x - 1);
          if (reduction == Reduction::Mode) {
            T values[8];
            for (int r = 0; r < rowCount; ++r) {
              values[2 * r] = rows[r][x0];
              values[2 * r + 1] = rows[r][x1];
            }
            line[x] = modeOf(values, 2 * rowCount);
            continue;
          }
          double sum = 0.0;
          for (int r = 0; r < rowCount; ++r)
            sum += static_cast<double>(rows[r][x0]) + static_cast<double>(rows[r][x1]);
          const double mean = sum / (2.0 * rowCount);
          if constexpr (std::is_floating_point_v<T>)
            line[x] = static_cast<T>(mean);
          else
            line[x] = static_cast<T>(std::floor(mean + 0.5));
        }
      }
    });
  });
  return result;
}

Volume halveResolution(const Volume& source, unsigned threads) {
  return downsample(source, Reduction::Mean, true, threads);
}

}  // namespace fluxel

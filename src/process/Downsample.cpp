#include "process/Downsample.h"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "core/Parallel.h"

namespace fluxel {

Volume halveResolution(const Volume& source, unsigned threads) {
  const Extent in = source.extent();
  auto half = [](std::size_t n) { return (n + 1) / 2; };
  const Extent out{half(in.x), half(in.y), half(in.z)};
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
      const std::size_t z0 = 2 * z, z1 = std::min(z0 + 1, in.z - 1);
      for (std::size_t y = 0; y < out.y; ++y) {
        const std::size_t y0 = 2 * y, y1 = std::min(y0 + 1, in.y - 1);
        const T* rows[4] = {src + (z0 * in.y + y0) * in.x, src + (z0 * in.y + y1) * in.x,
                            src + (z1 * in.y + y0) * in.x, src + (z1 * in.y + y1) * in.x};
        // Voxels counted twice where an odd axis ends: the mean of fewer.
        T* line = dst + (z * out.y + y) * out.x;
        for (std::size_t x = 0; x < out.x; ++x) {
          const std::size_t x0 = 2 * x, x1 = std::min(x0 + 1, in.x - 1);
          double sum = 0.0;
          for (const T* r : rows)
            sum += static_cast<double>(r[x0]) + static_cast<double>(r[x1]);
          const double mean = sum / 8.0;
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

}  // namespace fluxel

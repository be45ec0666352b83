#include "render/BlockRanges.h"

#include <algorithm>
#include <limits>
#include <utility>

#include "core/Parallel.h"

namespace fluxel {

float textureNormalization(VoxelType type) {
  return type == VoxelType::UInt8    ? 1.0f / 255.0f
         : type == VoxelType::UInt16 ? 1.0f / 65535.0f
                                     : 1.0f;
}

VoxelType storedVoxelType(const std::vector<const Volume*>& volumes) {
  for (const Volume* v : volumes) {
    if (v->type() != volumes[0]->type())
      return VoxelType::Float32;
  }
  return volumes[0]->type();
}

BlockRanges blockRanges(const Volume& volume) {
  constexpr std::size_t kBlock = BlockRanges::kBlock;
  const Extent e = volume.extent();
  BlockRanges r;
  r.grid = {(e.x + kBlock - 1) / kBlock, (e.y + kBlock - 1) / kBlock, (e.z + kBlock - 1) / kBlock};
  r.min.assign(r.blocks(), 0.0f);
  r.max.assign(r.blocks(), 0.0f);
  const float norm = textureNormalization(volume.type());
  // A block's range covers its voxels and a one-voxel border: exact, and
  // tighter than widening by whole neighbouring blocks.
  auto span = [](std::size_t b, std::size_t n) {
    const std::size_t lo = b * kBlock;
    return std::pair<std::size_t, std::size_t>(lo ? lo - 1 : 0, std::min(lo + kBlock + 1, n));
  };
  // Separably, a block plane (bz) at a time: each row's range per block
  // column, the runs of 8 voxels first (a loop of fixed length, which the
  // compiler unrolls) and the voxel either side then; those rows combined
  // over each block's y span, and the planes over its z span.
  const std::size_t gx = r.grid[0], gy = r.grid[1];
  parallelFor(0, r.grid[2], 0, [&](std::size_t bz) {
    // Plain names rather than structured bindings, which clang 14 does not
    // let the lambda below capture.
    const std::pair<std::size_t, std::size_t> zs = span(bz, e.z);
    const std::size_t z0 = zs.first, z1 = zs.second;
    visitVoxelType(volume.type(), [&](auto tag) {
      using T = decltype(tag);
      const T* data = reinterpret_cast<const T*>(volume.bytes().data());
      std::vector<T> rowMin(e.y * gx), rowMax(e.y * gx);
      std::vector<T> mn(gy * gx, std::numeric_limits<T>::max()),
          mx(gy * gx, std::numeric_limits<T>::lowest());
      for (std::size_t z = z0; z < z1; ++z) {
        for (std::size_t y = 0; y < e.y; ++y) {
          const T* line = data + (z * e.y + y) * e.x;
          T* lo = rowMin.data() + y * gx;
          T* hi = rowMax.data() + y * gx;
          for (std::size_t bx = 0; bx < gx; ++bx) {
            const std::size_t x0 = bx * kBlock;
            T a = std::numeric_limits<T>::max(), b = std::numeric_limits<T>::lowest();
            if (x0 + kBlock <= e.x) {
              for (std::size_t k = 0; k < kBlock; ++k) {
                a = std::min(a, line[x0 + k]);
                b = std::max(b, line[x0 + k]);
              }
            } else {
              for (std::size_t x = x0; x < e.x; ++x) {
                a = std::min(a, line[x]);
                b = std::max(b, line[x]);
              }
            }
            if (x0 > 0) {
              a = std::min(a, line[x0 - 1]);
              b = std::max(b, line[x0 - 1]);
            }
            if (x0 + kBlock < e.x) {
              a = std::min(a, line[x0 + kBlock]);
              b = std::max(b, line[x0 + kBlock]);
            }
            lo[bx] = a;
            hi[bx] = b;
          }
        }
        for (std::size_t by = 0; by < gy; ++by) {
          const auto [y0, y1] = span(by, e.y);
          T* lo = mn.data() + by * gx;
          T* hi = mx.data() + by * gx;
          for (std::size_t y = y0; y < y1; ++y) {
            const T* rlo = rowMin.data() + y * gx;
            const T* rhi = rowMax.data() + y * gx;
            for (std::size_t bx = 0; bx < gx; ++bx) {
              lo[bx] = std::min(lo[bx], rlo[bx]);
              hi[bx] = std::max(hi[bx], rhi[bx]);
            }
          }
        }
      }
      for (std::size_t i = 0; i < gy * gx; ++i) {
        r.min[bz * gy * gx + i] = static_cast<float>(mn[i]) * norm;
        r.max[bz * gy * gx + i] = static_cast<float>(mx[i]) * norm;
      }
    });
  });
  return r;
}

std::vector<std::uint8_t> marchOccupancy(const FrameRequest& request, const March& march,
                                         const std::vector<const BlockRanges*>& ranges,
                                         const std::vector<unsigned>& bitOf) {
  const std::size_t blocks = ranges.empty() ? 0 : ranges[0]->blocks();
  std::vector<std::uint8_t> occupied(blocks, 0);
  for (std::size_t i = 0; i < march.channels.size(); ++i) {
    const RenderChannel& rc = request.channels[march.channels[i]];
    const ValueMap map = valueMap(*rc.volume, rc.settings);
    const float margin = 1e-4f;
    const std::vector<float>& lo = ranges[i]->min;
    const std::vector<float>& hi = ranges[i]->max;
    const unsigned bit = bitOf.empty() ? 1u << i : bitOf[i];
    for (std::size_t b = 0; b < blocks; ++b) {
      const float vmin = lo[b] * map.scale + map.bias, vmax = hi[b] * map.scale + map.bias;
      if (vmax >= rc.settings.low - margin && vmin <= rc.settings.high + margin)
        occupied[b] = static_cast<std::uint8_t>(occupied[b] | bit);
    }
  }
  return occupied;
}

}  // namespace fluxel

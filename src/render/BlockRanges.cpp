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
  parallelFor(0, r.grid[2] * r.grid[1], 0, [&](std::size_t row) {
    const std::size_t bz = row / r.grid[1], by = row % r.grid[1];
    // Plain names rather than structured bindings, which clang 14 does not
    // let the lambda below capture.
    const std::pair<std::size_t, std::size_t> zs = span(bz, e.z), ys = span(by, e.y);
    const std::size_t z0 = zs.first, z1 = zs.second, y0 = ys.first, y1 = ys.second;
    visitVoxelType(volume.type(), [&](auto tag) {
      using T = decltype(tag);
      const T* data = reinterpret_cast<const T*>(volume.bytes().data());
      for (std::size_t bx = 0; bx < r.grid[0]; ++bx) {
        const auto [x0, x1] = span(bx, e.x);
        T mn = std::numeric_limits<T>::max(), mx = std::numeric_limits<T>::lowest();
        for (std::size_t z = z0; z < z1; ++z) {
          for (std::size_t y = y0; y < y1; ++y) {
            const T* line = data + (z * e.y + y) * e.x;
            for (std::size_t x = x0; x < x1; ++x) {
              mn = std::min(mn, line[x]);
              mx = std::max(mx, line[x]);
            }
          }
        }
        const std::size_t i = (bz * r.grid[1] + by) * r.grid[0] + bx;
        r.min[i] = static_cast<float>(mn) * norm;
        r.max[i] = static_cast<float>(mx) * norm;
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

#pragma once

// A multiscale image read brick by brick: each level of a pyramid cut into
// bricks (an OME-Zarr store's chunks), read only when a view needs them.
// What the out-of-core renderers draw from (scene/BrickCache.h).
#include <compare>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "core/Dataset.h"

namespace fluxel {

// One resolution level: its voxels and how they are cut.
struct BrickLevel {
  Extent extent{};           // voxels of the level
  glm::dvec3 spacing{1.0};   // of a voxel, in the source's unit
  Extent brick{64, 64, 64};  // voxels of a whole brick (those at the far edges are clipped)
  // Bricks along each axis.
  Extent bricks() const {
    return {(extent.x + brick.x - 1) / brick.x, (extent.y + brick.y - 1) / brick.y,
            (extent.z + brick.z - 1) / brick.z};
  }
};

// Which brick: of which level, time point and channel, and where (in bricks).
struct BrickKey {
  std::uint32_t level = 0, frame = 0, channel = 0;
  std::uint32_t x = 0, y = 0, z = 0;
  auto operator<=>(const BrickKey&) const = default;
};

// "level 1, time point 1, channel 2, brick (3, 0, 5)", for messages.
std::string describe(const BrickKey& key);

// A box of voxels [lo, hi) of one level.
struct VoxelBox {
  std::size_t x0 = 0, y0 = 0, z0 = 0, x1 = 0, y1 = 0, z1 = 0;
  Extent extent() const { return {x1 - x0, y1 - y0, z1 - z0}; }
  bool empty() const { return x1 <= x0 || y1 <= y0 || z1 <= z0; }
  bool operator==(const VoxelBox&) const = default;
};

class BrickSource {
 public:
  virtual ~BrickSource() = default;
  // Finest first; at least one.
  virtual const std::vector<BrickLevel>& levels() const = 0;
  virtual std::size_t channels() const = 0;
  virtual std::size_t frames() const = 0;
  virtual VoxelType type() const = 0;
  virtual const std::string& unit() const = 0;
  // The file or folder, for messages.
  virtual const std::string& source() const = 0;
  // The voxels of one brick, x fastest, of brickBox(key)'s extent; throws
  // Error naming the file and the brick when it cannot be read. Called from
  // several threads at once.
  virtual std::vector<std::byte> readBrick(const BrickKey& key) const = 0;

  // The voxels a brick covers in its level, clipped at the level's edges.
  VoxelBox brickBox(const BrickKey& key) const;
  std::size_t brickBytes(const BrickKey& key) const;
};

}  // namespace fluxel

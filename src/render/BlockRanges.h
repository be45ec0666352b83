#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/Volume.h"
#include "render/PassPlan.h"

namespace fluxel {

// Empty-space skipping: the range of stored values per block of kBlock³
// voxels, over every voxel a sample inside the block can touch (its voxels
// and a one-voxel border, which trilinear interpolation reaches). Values are
// normalized as textures read them: unsigned integers to [0, 1].
struct BlockRanges {
  static constexpr std::size_t kBlock = 8;  // voxels per block edge
  std::array<std::size_t, 3> grid{};        // blocks along x, y, z
  std::vector<float> min, max;              // per block, x fastest

  std::size_t blocks() const { return grid[0] * grid[1] * grid[2]; }
};

BlockRanges blockRanges(const Volume& volume);

// The type channels are stored in together: theirs when they share it,
// otherwise floats normalized as textures read them.
VoxelType storedVoxelType(const std::vector<const Volume*>& volumes);

// What a texture of `type` returns per stored unit: 1/255, 1/65535 or 1.
float textureNormalization(VoxelType type);

// Per block, bit bitOf[i] set when march channel i has a voxel inside its
// [low, high] there (a sample there may be visible); without bitOf, bit i.
// `ranges[i]` belongs to the march's channel i; all share one grid.
std::vector<std::uint8_t> marchOccupancy(const FrameRequest& request, const March& march,
                                         const std::vector<const BlockRanges*>& ranges,
                                         const std::vector<unsigned>& bitOf = {});

}  // namespace fluxel

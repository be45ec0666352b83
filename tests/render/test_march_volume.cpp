// The CPU ray caster's copy of the data: interleaved channels with a border
// repeating the edge, and the pair maxima of fine skipping, against direct
// computation on small volumes of odd sizes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "core/Error.h"
#include "render/BlockRanges.h"
#include "render/cpu/MarchVolume.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

template <typename T>
Volume randomVolume(VoxelType type, Extent e, unsigned seed) {
  Volume v = Volume::allocate(type, e);
  std::mt19937 rng(seed);
  for (auto& x : v.voxels<T>())
    x = static_cast<T>(rng() % 60000);
  return v;
}

template <typename T>
void checkCopy(VoxelType type, Extent e) {
  const Volume a = randomVolume<T>(type, e, 1), b = randomVolume<T>(type, e, 2);
  const MarchVolume copy({&a, &b});
  ASSERT_EQ(copy.type(), type);
  const auto& p = copy.paddedExtent();
  ASSERT_EQ(p[0], e.x + 4);
  const T* data = copy.data<T>();
  auto clampTo = [](std::ptrdiff_t i, std::size_t n) {
    return static_cast<std::size_t>(std::clamp<std::ptrdiff_t>(i - 2, 0, std::ptrdiff_t(n) - 1));
  };
  auto at = [&](std::size_t x, std::size_t y, std::size_t z, std::size_t lane) {
    return data[z * copy.strideZ() + y * copy.strideY() + x * MarchVolume::kLanes + lane];
  };
  for (std::size_t z = 0; z < p[2]; ++z) {
    for (std::size_t y = 0; y < p[1]; ++y) {
      for (std::size_t x = 0; x < p[0]; ++x) {
        const std::size_t sx = clampTo(std::ptrdiff_t(x), e.x),
                          sy = clampTo(std::ptrdiff_t(y), e.y),
                          sz = clampTo(std::ptrdiff_t(z), e.z);
        ASSERT_EQ(at(x, y, z, 0), a.voxels<T>()[a.index(sx, sy, sz)]);
        ASSERT_EQ(at(x, y, z, 1), b.voxels<T>()[b.index(sx, sy, sz)]);
        ASSERT_EQ(at(x, y, z, 2), T{});
        ASSERT_EQ(at(x, y, z, 3), T{});
      }
    }
  }
  // Pair (i, j, k): the largest of padded voxels 2i .. 2i + 2 per axis.
  const auto& g = copy.pairGrid();
  const T* pairMax = copy.pairMax<T>();
  for (std::size_t k = 0; k < g[2]; ++k) {
    for (std::size_t j = 0; j < g[1]; ++j) {
      for (std::size_t i = 0; i < g[0]; ++i) {
        for (std::size_t lane = 0; lane < MarchVolume::kLanes; ++lane) {
          T expected = std::numeric_limits<T>::lowest();
          for (std::size_t z = 2 * k; z < std::min(2 * k + 3, p[2]); ++z)
            for (std::size_t y = 2 * j; y < std::min(2 * j + 3, p[1]); ++y)
              for (std::size_t x = 2 * i; x < std::min(2 * i + 3, p[0]); ++x)
                expected = std::max(expected, at(x, y, z, lane));
          ASSERT_EQ(pairMax[((k * g[1] + j) * g[0] + i) * MarchVolume::kLanes + lane], expected)
              << i << "," << j << "," << k << " lane " << lane;
        }
      }
    }
  }
  // Every floor voxel a sample can have (padded 1 .. n + 1) has its pair.
  EXPECT_GE(g[0], (e.x + 1) / 2 + 1);
  EXPECT_GE(g[2], (e.z + 1) / 2 + 1);
}

TEST(MarchVolume, InterleavesWithABorderAndKnowsPairMaxima) {
  checkCopy<std::uint8_t>(VoxelType::UInt8, {13, 9, 7});
  checkCopy<std::uint16_t>(VoxelType::UInt16, {13, 9, 7});
  // Deep enough that the threads take several runs of pairs along z.
  checkCopy<std::uint16_t>(VoxelType::UInt16, {6, 5, 41});
}

// Empty-space skipping's block ranges: per block of 8³, the smallest and
// largest value over its voxels and a one-voxel border, normalized as
// textures read them; against a direct scan, on sizes that are not
// multiples of 8 (partial blocks at every far edge).
template <typename T>
void checkBlockRanges(VoxelType type, Extent e, float norm) {
  const Volume v = randomVolume<T>(type, e, 7);
  const BlockRanges r = blockRanges(v);
  constexpr std::size_t B = BlockRanges::kBlock;
  ASSERT_EQ(r.grid[0], (e.x + B - 1) / B);
  ASSERT_EQ(r.grid[2], (e.z + B - 1) / B);
  for (std::size_t bz = 0; bz < r.grid[2]; ++bz)
    for (std::size_t by = 0; by < r.grid[1]; ++by)
      for (std::size_t bx = 0; bx < r.grid[0]; ++bx) {
        T lo = std::numeric_limits<T>::max(), hi = std::numeric_limits<T>::lowest();
        const auto from = [](std::size_t b) { return b * B > 0 ? b * B - 1 : 0; };
        const auto to = [](std::size_t b, std::size_t n) { return std::min(b * B + B + 1, n); };
        for (std::size_t z = from(bz); z < to(bz, e.z); ++z)
          for (std::size_t y = from(by); y < to(by, e.y); ++y)
            for (std::size_t x = from(bx); x < to(bx, e.x); ++x) {
              lo = std::min(lo, v.voxels<T>()[v.index(x, y, z)]);
              hi = std::max(hi, v.voxels<T>()[v.index(x, y, z)]);
            }
        const std::size_t i = (bz * r.grid[1] + by) * r.grid[0] + bx;
        ASSERT_EQ(r.min[i], static_cast<float>(lo) * norm) << bx << "," << by << "," << bz;
        ASSERT_EQ(r.max[i], static_cast<float>(hi) * norm) << bx << "," << by << "," << bz;
      }
}

TEST(MarchVolume, BlockRangesCoverEachBlockAndItsBorder) {
  checkBlockRanges<std::uint8_t>(VoxelType::UInt8, {21, 17, 19}, 1.0f / 255.0f);
  checkBlockRanges<std::uint16_t>(VoxelType::UInt16, {8, 9, 16}, 1.0f / 65535.0f);
  checkBlockRanges<float>(VoxelType::Float32, {5, 30, 3}, 1.0f);
}

TEST(MarchVolume, MixedTypesBecomeNormalizedFloats) {
  const Extent e{5, 4, 3};
  const Volume a = randomVolume<std::uint8_t>(VoxelType::UInt8, e, 3);
  const Volume b = randomVolume<std::uint16_t>(VoxelType::UInt16, e, 4);
  const MarchVolume copy({&a, &b});
  ASSERT_EQ(copy.type(), VoxelType::Float32);
  EXPECT_EQ(copy.normalization(), 1.0f);
  const float* data = copy.data<float>();
  const std::size_t at = 2 * copy.strideZ() + 2 * copy.strideY() + 2 * MarchVolume::kLanes;
  EXPECT_FLOAT_EQ(data[at], a.voxels<std::uint8_t>()[0] / 255.0f);
  EXPECT_FLOAT_EQ(data[at + 1], b.voxels<std::uint16_t>()[0] / 65535.0f);
}

TEST(MarchVolume, RefusesNoChannelsOrMoreThanFour) {
  const Volume a = randomVolume<std::uint8_t>(VoxelType::UInt8, {2, 2, 2}, 5);
  EXPECT_THROW(MarchVolume({}), Error);
  EXPECT_THROW(MarchVolume({&a, &a, &a, &a, &a}), Error);
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

// Resampling onto a world grid: exact copies where the grid's points are
// voxel centres, trilinear values between them, nothing outside the box.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>

#include "process/Resample.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

Volume ramp(Extent e) {
  Volume v = Volume::allocate(VoxelType::UInt16, e);
  auto voxels = v.voxels<std::uint16_t>();
  for (std::size_t z = 0; z < e.z; ++z)
    for (std::size_t y = 0; y < e.y; ++y)
      for (std::size_t x = 0; x < e.x; ++x)
        voxels[(z * e.y + y) * e.x + x] = static_cast<std::uint16_t>(100 * x + 10 * y + z);
  v.setUnit("µm");
  return v;
}

std::uint16_t at(const Volume& v, std::size_t x, std::size_t y, std::size_t z) {
  const Extent e = v.extent();
  return v.voxels<std::uint16_t>()[(z * e.y + y) * e.x + x];
}

TEST(Resample, WholeVoxelShiftsCopyExactlyAndFillOutside) {
  std::mt19937 rng(5);
  Volume v = Volume::allocate(VoxelType::UInt8, {7, 6, 5});
  for (auto& x : v.voxels<std::uint8_t>())
    x = static_cast<std::uint8_t>(1 + rng() % 255);
  const glm::dmat4 toVoxel = glm::inverse(voxelToWorld(v.extent(), {1, 1, 1}, {}));
  // A grid two voxels to the left and one above: the data shifted by (2, 1, 0).
  const WorldGrid grid{{-2.0, -1.0, 0.0}, {1.0, 1.0, 1.0}, {10, 8, 5}};
  const Volume out = resample(v, toVoxel, grid);
  EXPECT_EQ(out.extent(), grid.extent);
  for (std::size_t z = 0; z < 5; ++z)
    for (std::size_t y = 0; y < 8; ++y)
      for (std::size_t x = 0; x < 10; ++x) {
        const std::uint8_t got = out.voxels<std::uint8_t>()[(z * 8 + y) * 10 + x];
        const bool inside = x >= 2 && x < 9 && y >= 1 && y < 7;
        const std::uint8_t want =
            inside ? v.voxels<std::uint8_t>()[(z * 6 + (y - 1)) * 7 + (x - 2)] : 0;
        ASSERT_EQ(got, want) << x << "," << y << "," << z;
      }
}

TEST(Resample, BetweenVoxelCentresValuesAreTrilinear) {
  // A linear ramp is reproduced exactly by trilinear interpolation.
  const Volume v = ramp({8, 8, 8});
  const glm::dvec3 spacing(2.0);
  const glm::dmat4 toVoxel = glm::inverse(voxelToWorld(v.extent(), spacing, {}));
  const WorldGrid grid{{0.0, 0.0, 0.0}, {1.0, 1.0, 1.0}, {15, 15, 15}};
  const Volume out = resample(v, toVoxel, grid);
  EXPECT_EQ(out.spacing(), glm::dvec3(1.0));
  EXPECT_EQ(out.unit(), "µm");
  EXPECT_EQ(at(out, 0, 0, 0), 0);
  EXPECT_EQ(at(out, 1, 0, 0), 50);            // halfway between x = 0 and 1
  EXPECT_EQ(at(out, 3, 5, 7), 150 + 25 + 4);  // (1.5, 2.5, 3.5) rounded: 150 + 25 + 3.5
  EXPECT_EQ(at(out, 14, 14, 14), 700 + 70 + 7);
}

TEST(Resample, AQuarterTurnMovesVoxelsAsTheRotationSays) {
  const Volume v = ramp({5, 5, 1});
  const Placement turned{{0.0, 0.0, 0.0}, {0.0, 0.0, 90.0}};
  const glm::dmat4 toVoxel = glm::inverse(voxelToWorld(v.extent(), {1, 1, 1}, turned));
  const WorldGrid grid{{0.0, 0.0, 0.0}, {1.0, 1.0, 1.0}, {5, 5, 1}};
  const Volume out = resample(v, toVoxel, grid);
  // About the centre (2, 2): voxel (x, y) lands at (4 - y, x).
  for (std::size_t y = 0; y < 5; ++y)
    for (std::size_t x = 0; x < 5; ++x)
      EXPECT_EQ(at(out, 4 - y, x, 0), at(v, x, y, 0)) << x << "," << y;
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

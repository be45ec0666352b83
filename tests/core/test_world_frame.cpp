// The world frame: where a dataset's voxels land, the box it covers, and the
// grid a view of several datasets is drawn on.
#include <gtest/gtest.h>

#include <cmath>

#include "core/WorldFrame.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

glm::dvec3 apply(const glm::dmat4& m, glm::dvec3 p) {
  return glm::dvec3(m * glm::dvec4(p, 1.0));
}

void expectNear(glm::dvec3 a, glm::dvec3 b) {
  EXPECT_NEAR(a.x, b.x, 1e-9);
  EXPECT_NEAR(a.y, b.y, 1e-9);
  EXPECT_NEAR(a.z, b.z, 1e-9);
}

TEST(WorldFrame, VoxelCentresSitAtTheOffsetPlusIndexTimesSpacing) {
  const Extent e{10, 20, 5};
  const glm::dvec3 s(0.5, 0.25, 2.0);
  expectNear(apply(voxelToWorld(e, s, {}), {0, 0, 0}), {0, 0, 0});
  expectNear(apply(voxelToWorld(e, s, {}), {3, 4, 2}), {1.5, 1.0, 4.0});
  const Placement moved{{10.0, -5.0, 1.0}, {0.0, 0.0, 0.0}};
  expectNear(apply(voxelToWorld(e, s, moved), {3, 4, 2}), {11.5, -4.0, 5.0});
  // A quarter turn about z turns about the dataset's centre: the centre
  // stays, +x goes to +y.
  const Placement turned{{0.0, 0.0, 0.0}, {0.0, 0.0, 90.0}};
  const glm::dvec3 centre(4.5 * 0.5, 9.5 * 0.25, 2.0 * 2.0);
  expectNear(apply(voxelToWorld(e, s, turned), {4.5, 9.5, 2.0}), centre);
  expectNear(apply(voxelToWorld(e, s, turned), {6.5, 9.5, 2.0}), centre + glm::dvec3(0, 1.0, 0));
}

TEST(WorldFrame, TheBoxReachesHalfAVoxelBeyondTheOuterCentres) {
  const WorldBox b = worldBox({10, 20, 5}, {0.5, 0.25, 2.0}, {{1.0, 2.0, 3.0}, {}});
  expectNear(b.min, {1.0 - 0.25, 2.0 - 0.125, 3.0 - 1.0});
  expectNear(b.max, {1.0 + 4.75, 2.0 + 4.875, 3.0 + 9.0});
}

TEST(WorldFrame, TheUnionGridHoldsEveryDatasetOnTheFirstsVoxelCentres) {
  // A 1 µm dataset and a coarser, shifted one reaching further.
  const PlacedExtent fine{{20, 20, 10}, {1.0, 1.0, 1.0}, {}};
  const PlacedExtent coarse{{10, 10, 10}, {2.0, 2.0, 2.0}, {{-5.0, 4.0, 0.0}, {}}};
  const WorldGrid g = unionGrid({fine, coarse}, 0);
  expectNear(g.spacing, {1.0, 1.0, 1.0});
  // The boxes: x -6 … 19.5, y -0.5 … 23, z -1 … 19.5; grid points on the
  // fine dataset's voxel centres, the first cell reaching the low corner.
  expectNear(g.origin, {-6.0, 0.0, -1.0});
  EXPECT_EQ(g.extent.x, 26u);  // cells -6.5 … 19.5
  EXPECT_EQ(g.extent.y, 24u);  // cells -0.5 … 23.5
  EXPECT_EQ(g.extent.z, 21u);  // cells -1.5 … 19.5
  // Too many voxels: the spacing grows alike on every axis until it fits.
  const WorldGrid small = unionGrid({fine, coarse}, 1000);
  EXPECT_LE(small.extent.x * small.extent.y * small.extent.z, 1000u);
  EXPECT_NEAR(small.spacing.x, small.spacing.z, 1e-12);
  EXPECT_GT(small.spacing.x, 2.0);
}

TEST(WorldFrame, UnitsOfLengthConvert) {
  EXPECT_DOUBLE_EQ(micrometresPer("µm"), 1.0);
  EXPECT_DOUBLE_EQ(micrometresPer("um"), 1.0);
  EXPECT_DOUBLE_EQ(micrometresPer("nm"), 1e-3);
  EXPECT_DOUBLE_EQ(micrometresPer("mm"), 1e3);
  EXPECT_DOUBLE_EQ(micrometresPer("pixel"), 0.0);
  EXPECT_DOUBLE_EQ(micrometresPer(""), 0.0);
}

// A box of a dataset's voxels, placed by boxPlacement, puts each voxel
// where the whole has it, turned or not.
TEST(WorldFrame, ABoxOfTheVoxelsLiesWhereTheWholeHasThem) {
  const Extent whole{40, 30, 12}, origin{9, 4, 3}, box{13, 20, 6};
  const glm::dvec3 s(0.5, 0.25, 2.0);
  for (const Placement& p : {Placement{}, Placement{{3.0, -2.0, 7.0}, {}},
                             Placement{{1.0, 2.0, -3.0}, {20.0, -35.0, 110.0}}}) {
    const glm::dmat4 wholeToWorld = voxelToWorld(whole, s, p);
    const glm::dmat4 boxToWorld = voxelToWorld(box, s, boxPlacement(p, whole, origin, box, s));
    for (const glm::dvec3 i : {glm::dvec3(0, 0, 0), glm::dvec3(12, 19, 5), glm::dvec3(3, 7, 1)}) {
      const glm::dvec3 inWhole = i + glm::dvec3(origin.x, origin.y, origin.z);
      expectNear(apply(boxToWorld, i), apply(wholeToWorld, inWhole));
    }
  }
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

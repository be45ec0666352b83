// Every real file in ../shared/data opens with the size, channels, type and
// spacing that its README lists.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>

#include "io/ReaderRegistry.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

// The README gives spacings rounded to three or four digits (spots_2ch.tif
// stores 0.094134 µm as 0.094): compare within 0.2 %.
void expectSpacing(const Dataset& d, glm::dvec3 expected) {
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(d.spacing()[a], expected[a], 2e-3 * expected[a]) << "axis " << a;
  }
}

// The maximum of a channel: real data is never all zero, and the two channels
// of these files differ.
std::uint16_t maxOf(const Volume& v) {
  const auto voxels = v.voxels<std::uint16_t>();
  return *std::max_element(voxels.begin(), voxels.end());
}

TEST(SharedData, NucleusConfocalWidefieldImageJHyperstack) {
  const Dataset d = openDataset(test::sharedData() / "imagej/nucleus_confocal_widefield_2ch.tif");
  EXPECT_EQ(d.reader(), "tiff/imagej");
  EXPECT_EQ(d.extent(), (Extent{133, 130, 45}));
  EXPECT_EQ(d.channelCount(), 2u);
  EXPECT_EQ(d.frameCount(), 1u);
  EXPECT_EQ(d.type(), VoxelType::UInt16);
  expectSpacing(d, {0.512, 0.512, 0.4994});
  EXPECT_EQ(d.unit(), "µm");  // stored as "micron"
  EXPECT_GT(maxOf(d.volume(0)), 0);
  EXPECT_NE(maxOf(d.volume(0)), maxOf(d.volume(1)));
}

TEST(SharedData, SpotsCompositeWithEscapedMicronUnit) {
  const Dataset d = openDataset(test::sharedData() / "imagej/spots_2ch.tif");
  EXPECT_EQ(d.extent(), (Extent{89, 88, 17}));
  EXPECT_EQ(d.channelCount(), 2u);
  EXPECT_EQ(d.type(), VoxelType::UInt16);
  expectSpacing(d, {0.094, 0.094, 0.4});
  EXPECT_EQ(d.unit(), "µm");  // stored as the literal text \u00B5m
  // Composite mode with LUTs: each channel has a colour.
  EXPECT_TRUE(d.channels()[0].color.has_value());
  EXPECT_TRUE(d.channels()[1].color.has_value());
  EXPECT_GT(maxOf(d.volume(1)), 0);
}

TEST(SharedData, CellfinderPlanesOneFolderPerChannel) {
  ReadOptions options;
  options.spacing = glm::dvec3(2.0, 2.0, 5.0);  // the lab's values; not in the files
  options.unit = "µm";
  const Dataset d = openDataset(test::sharedData() / "planes/cellfinder_crop", options);
  EXPECT_EQ(d.reader(), "tiff-planes");
  EXPECT_EQ(d.extent(), (Extent{667, 510, 30}));
  ASSERT_EQ(d.channelCount(), 2u);
  EXPECT_EQ(d.channels()[0].name, "ch0");
  EXPECT_EQ(d.channels()[1].name, "ch1");
  EXPECT_EQ(d.type(), VoxelType::UInt16);
  expectSpacing(d, {2.0, 2.0, 5.0});
  EXPECT_GT(maxOf(d.volume(0)), 0);
}

TEST(SharedData, CellfinderChannelFolderAndPatternAgree) {
  const auto root = test::sharedData() / "planes/cellfinder_crop";
  const Dataset folder = openDataset(root / "ch1");
  const Dataset pattern = openDataset(root / "ch1/ch*.tif");
  EXPECT_EQ(folder.extent(), (Extent{667, 510, 30}));
  ASSERT_EQ(pattern.extent(), folder.extent());
  EXPECT_TRUE(std::equal(folder.volume(0).bytes().begin(), folder.volume(0).bytes().end(),
                         pattern.volume(0).bytes().begin()));
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

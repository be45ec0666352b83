#include <gtest/gtest.h>

#include <cstdint>

#include "core/Dataset.h"
#include "core/Error.h"
#include "core/Volume.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

TEST(Volume, StoresVoxelsInNativeTypeXFastest) {
  Volume v = Volume::zeros(VoxelType::UInt16, {4, 3, 2});
  EXPECT_EQ(v.voxelCount(), 24u);
  EXPECT_EQ(v.byteSize(), 48u);
  auto voxels = v.voxels<std::uint16_t>();
  for (auto x : voxels)
    EXPECT_EQ(x, 0);
  voxels[v.index(3, 2, 1)] = 777;
  EXPECT_EQ(voxels[23], 777);
  EXPECT_DOUBLE_EQ(v.valueAt(3, 2, 1), 777.0);
}

TEST(Volume, TypedViewOfTheWrongTypeThrows) {
  Volume v = Volume::zeros(VoxelType::UInt8, {2, 2, 2});
  EXPECT_THROW(v.voxels<float>(), Error);
}

TEST(Volume, CloneCopiesDataAndSpacing) {
  Volume v = Volume::zeros(VoxelType::Float32, {2, 2, 1});
  v.voxels<float>()[1] = 2.5f;
  v.setSpacing({0.5, 0.5, 2.0});
  v.setUnit("µm");
  Volume c = v.clone();
  v.voxels<float>()[1] = 0.0f;
  EXPECT_FLOAT_EQ(c.voxels<float>()[1], 2.5f);
  EXPECT_EQ(c.spacing(), glm::dvec3(0.5, 0.5, 2.0));
  EXPECT_EQ(c.unit(), "µm");
}

TEST(Dataset, AppendChannelsKeepsFrameMajorOrder) {
  Dataset a({{"a", {}}}, 2);
  Dataset b({{"b", {}}, {"c", {}}}, 2);
  for (std::size_t t = 0; t < 2; ++t) {
    a.setVolume(0, t, Volume::zeros(VoxelType::UInt8, {1, 1, 1}));
    a.volume(0, t).voxels<std::uint8_t>()[0] = static_cast<std::uint8_t>(10 + t);
    for (std::size_t c = 0; c < 2; ++c) {
      b.setVolume(c, t, Volume::zeros(VoxelType::UInt8, {1, 1, 1}));
      b.volume(c, t).voxels<std::uint8_t>()[0] = static_cast<std::uint8_t>(20 + 10 * c + t);
    }
  }
  a.appendChannels(std::move(b));
  ASSERT_EQ(a.channelCount(), 3u);
  EXPECT_EQ(a.channels()[2].name, "c");
  EXPECT_EQ(a.volume(0, 1).voxels<std::uint8_t>()[0], 11);
  EXPECT_EQ(a.volume(1, 0).voxels<std::uint8_t>()[0], 20);
  EXPECT_EQ(a.volume(2, 1).voxels<std::uint8_t>()[0], 31);
}

TEST(Dataset, AppendChannelsRejectsDifferentSizes) {
  Dataset a({{"a", {}}}, 1);
  a.setVolume(0, 0, Volume::zeros(VoxelType::UInt8, {2, 1, 1}));
  Dataset b({{"b", {}}}, 1);
  b.setVolume(0, 0, Volume::zeros(VoxelType::UInt8, {1, 1, 1}));
  EXPECT_THROW(a.appendChannels(std::move(b)), Error);
}

TEST(Dataset, OutOfRangeChannelThrows) {
  Dataset a({{"a", {}}}, 1);
  EXPECT_THROW(a.volume(1, 0), Error);
}

// Channels × frames come from files: a count past what a dataset can list,
// or whose product wraps, is refused before anything is sized by it.
TEST(Dataset, RefusesMoreVolumesThanItCanList) {
  try {
    Dataset d(std::vector<ChannelInfo>(3), std::size_t{6148914691236517206});
    FAIL() << "a wrapped count was taken";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::TooLarge);
  }
  EXPECT_THROW(Dataset(std::vector<ChannelInfo>(4097), 4097), Error);
  EXPECT_EQ(Dataset(std::vector<ChannelInfo>(2), 1000).frameCount(), 1000u);
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

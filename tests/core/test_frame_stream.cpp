// Streamed time series (core/Dataset.h, core/FrameStream.h): time points read
// when shown, the next one read ahead on the loader thread, and a budget of
// bytes that holds at least the one shown and the next.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "core/Dataset.h"
#include "core/Error.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

constexpr Extent kExtent{8, 4, 2};
constexpr std::size_t kChannels = 2;
constexpr std::size_t kFrameBytes = 8 * 4 * 2 * 2 * kChannels;  // u16

// Voxel i of channel c at time point t holds t * 100 + c * 10 + i % 10.
class CountingSource final : public FrameSource {
 public:
  std::vector<Volume> readFrame(std::size_t frame) const override {
    if (slow)
      std::this_thread::sleep_for(std::chrono::milliseconds(30));
    ++reads;
    if (frame == broken)
      throw Error(ErrorCode::Corrupt, "series.tif",
                  "time point " + std::to_string(frame + 1) + " is damaged");
    std::vector<Volume> volumes;
    for (std::size_t c = 0; c < kChannels; ++c) {
      Volume v =
          Volume::allocate(VoxelType::UInt16, frame == wrongSize ? Extent{2, 2, 2} : kExtent);
      auto voxels = v.voxels<std::uint16_t>();
      for (std::size_t i = 0; i < voxels.size(); ++i)
        voxels[i] = static_cast<std::uint16_t>(frame * 100 + c * 10 + i % 10);
      volumes.push_back(std::move(v));
    }
    return volumes;
  }
  mutable std::atomic<int> reads{0};
  std::size_t broken = 1000, wrongSize = 1000;
  bool slow = false;
};

Dataset series(std::shared_ptr<CountingSource> source, std::size_t frames, std::size_t budget) {
  const FrameShape shape{VoxelType::UInt16, kExtent, {0.5, 0.5, 2.0}, "µm", kChannels};
  return Dataset::streamed({ChannelInfo{"a", {}}, ChannelInfo{"b", {}}}, frames, shape,
                           std::move(source), budget);
}

std::uint16_t first(const Dataset& d, std::size_t c, std::size_t t) {
  return d.volume(c, t).voxels<std::uint16_t>()[3];
}

TEST(FrameStream, ATimePointIsReadWhenShownAndTheNextAhead) {
  auto source = std::make_shared<CountingSource>();
  source->slow = true;  // so that the read ahead is still running when asked for
  Dataset d = series(source, 10, 100 * kFrameBytes);
  EXPECT_TRUE(d.isStreamed());
  EXPECT_EQ(d.extent(), kExtent);
  EXPECT_EQ(d.type(), VoxelType::UInt16);
  EXPECT_EQ(d.unit(), "µm");
  EXPECT_EQ(d.byteSize(), 10 * kFrameBytes);
  EXPECT_EQ(d.residentBytes(), 0u);
  EXPECT_THROW(d.volume(0, 0), Error);  // not shown yet

  d.showFrame(0, 1);
  ASSERT_TRUE(d.isResident(0));
  EXPECT_EQ(first(d, 1, 0), 13);
  EXPECT_DOUBLE_EQ(d.volume(1, 0).spacing().z, 2.0);
  EXPECT_EQ(d.volume(0, 0).unit(), "µm");
  // Time point 1 is being read ahead: showing it takes that read, not another.
  d.showFrame(1, 2);
  EXPECT_EQ(first(d, 0, 1), 103);
  d.showFrame(2, 3);
  EXPECT_EQ(first(d, 1, 2), 213);
  d.showFrame(3);
  EXPECT_EQ(first(d, 1, 3), 313);
  // Each time point read once, by the loader thread.
  EXPECT_EQ(source->reads, 4);
  EXPECT_EQ(d.framesRead(), 4u);
  // Shown again: resident, nothing read.
  d.showFrame(0);
  EXPECT_EQ(first(d, 0, 0), 3);
  EXPECT_EQ(source->reads, 4);
}

TEST(FrameStream, PlayingThroughKeepsWithinTheBudget) {
  auto source = std::make_shared<CountingSource>();
  Dataset d = series(source, 40, 3 * kFrameBytes);
  for (std::size_t loop = 0; loop < 2; ++loop) {
    for (std::size_t t = 0; t < 40; ++t) {
      d.showFrame(t, (t + 1) % 40);
      ASSERT_EQ(first(d, 1, t), t * 100 + 13);
      // Three time points at most, the one read ahead among them.
      EXPECT_LE(d.residentBytes(), 2 * kFrameBytes);
      std::size_t resident = 0;
      for (std::size_t u = 0; u < 40; ++u)
        resident += d.isResident(u) ? 1 : 0;
      EXPECT_LE(resident, 2u);
    }
  }
  // Each time point read once per pass, and time point 0 ahead of a third.
  EXPECT_GE(source->reads, 80);
  EXPECT_LE(source->reads, 81);
}

TEST(FrameStream, ABudgetBelowTwoTimePointsStillKeepsTheShownAndTheNext) {
  auto source = std::make_shared<CountingSource>();
  Dataset d = series(source, 5, 1);
  d.showFrame(0, 1);
  d.showFrame(1, 2);
  EXPECT_TRUE(d.isResident(1));
  EXPECT_FALSE(d.isResident(0));
  d.showFrame(4);  // backwards and forwards: always the one shown
  EXPECT_EQ(first(d, 0, 4), 403);
  EXPECT_THROW(d.showFrame(5), Error);
}

TEST(FrameStream, ALargeBudgetKeepsEveryTimePoint) {
  auto source = std::make_shared<CountingSource>();
  Dataset d = series(source, 6, 100 * kFrameBytes);
  for (std::size_t loop = 0; loop < 3; ++loop) {
    for (std::size_t t = 0; t < 6; ++t)
      d.showFrame(t, (t + 1) % 6);
  }
  EXPECT_EQ(d.residentBytes(), 6 * kFrameBytes);
  EXPECT_EQ(source->reads, 6);
}

TEST(FrameStream, AnUnreadableTimePointIsAnErrorAndTheShownOneStays) {
  auto source = std::make_shared<CountingSource>();
  source->broken = 3;
  source->wrongSize = 4;
  Dataset d = series(source, 6, 2 * kFrameBytes);
  d.setSource("series.tif");
  d.showFrame(2, 3);  // reads 3 ahead, which fails there
  try {
    d.showFrame(3);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::Corrupt);
    EXPECT_NE(std::string(e.what()).find("time point 4 is damaged"), std::string::npos) << e.what();
  }
  EXPECT_EQ(first(d, 0, 2), 203);  // still there
  try {
    d.showFrame(4);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::Inconsistent);
    EXPECT_NE(std::string(e.what()).find("time point 5 differs"), std::string::npos) << e.what();
  }
  d.showFrame(5);
  EXPECT_EQ(first(d, 1, 5), 513);
}

TEST(FrameStream, WithFrameReadsATimePointForTheMomentOnly) {
  auto source = std::make_shared<CountingSource>();
  Dataset d = series(source, 8, 2 * kFrameBytes);
  d.showFrame(0);
  std::uint16_t seen = 0;
  d.withFrame(6, [&](const std::vector<const Volume*>& volumes) {
    ASSERT_EQ(volumes.size(), kChannels);
    seen = volumes[1]->voxels<std::uint16_t>()[0];
  });
  EXPECT_EQ(seen, 610);
  EXPECT_FALSE(d.isResident(6));
  d.withFrame(0, [&](const std::vector<const Volume*>& volumes) {
    EXPECT_EQ(volumes[0], &d.volume(0, 0));  // the resident one, not a copy
  });
}

TEST(FrameStream, TwoStreamedSeriesJoinAsChannelsAndStreamTogether) {
  auto a = std::make_shared<CountingSource>();
  auto b = std::make_shared<CountingSource>();
  Dataset d = series(a, 4, 2 * kFrameBytes);
  d.appendChannels(series(b, 4, 2 * kFrameBytes));
  ASSERT_EQ(d.channelCount(), 4u);
  EXPECT_TRUE(d.isStreamed());
  d.showFrame(2);
  EXPECT_EQ(first(d, 3, 2), 213);  // channel 1 of the second
  // Joined to a series in memory, a streamed one is read whole.
  Dataset whole({ChannelInfo{}}, 4);
  for (std::size_t t = 0; t < 4; ++t)
    whole.setVolume(0, t, Volume::zeros(VoxelType::UInt16, kExtent));
  Dataset s = series(std::make_shared<CountingSource>(), 4, 1);
  s.showFrame(1);
  s.appendChannels(std::move(whole));
  EXPECT_FALSE(s.isStreamed());
  EXPECT_EQ(s.channelCount(), 3u);
  EXPECT_EQ(first(s, 1, 3), 313);
  EXPECT_EQ(first(s, 0, 1), 103);
}

TEST(FrameStream, AFreedVolumesLifetimeExpires) {
  std::weak_ptr<const void> life;
  {
    Volume v = Volume::zeros(VoxelType::UInt8, {2, 2, 2});
    life = v.lifetime();
    EXPECT_FALSE(life.expired());
    Volume moved = std::move(v);
    EXPECT_FALSE(life.expired());
  }
  EXPECT_TRUE(life.expired());
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

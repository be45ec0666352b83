// Default settings for new data: framing on the foreground and auto exposure.
#include <gtest/gtest.h>

#include <algorithm>

#include "render/CpuRenderer.h"
#include "render/DefaultSettings.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

// One uint8 channel, 0 outside a centred box of half-size `half` voxels on
// each axis and `value` inside.
Dataset boxDataset(std::size_t n, std::size_t half, std::uint8_t value) {
  Dataset d({ChannelInfo{"box", std::nullopt}}, 1);
  Volume v = Volume::zeros(VoxelType::UInt8, {n, n, n});
  auto voxels = v.voxels<std::uint8_t>();
  const std::size_t c = n / 2;
  for (std::size_t z = c - half; z < c + half; ++z)
    for (std::size_t y = c - half; y < c + half; ++y)
      for (std::size_t x = c - half; x < c + half; ++x)
        voxels[v.index(x, y, z)] = value;
  d.setVolume(0, 0, std::move(v));
  return d;
}

ChannelSettings plainChannel() {
  ChannelSettings s;
  s.rangeMin = 0;
  s.rangeMax = 255;
  s.low = 0.05f;
  s.shading = false;
  return s;
}

// Noise around 20 with a bright cube whose brightness grows with time.
Dataset brighteningSeries(std::size_t frames) {
  Dataset d({ChannelInfo{}}, frames);
  for (std::size_t t = 0; t < frames; ++t) {
    Volume v = Volume::zeros(VoxelType::UInt8, {32, 32, 16});
    auto voxels = v.voxels<std::uint8_t>();
    std::uint32_t seed = 7;
    for (std::size_t i = 0; i < voxels.size(); ++i) {
      seed = seed * 1664525u + 1013904223u;
      voxels[i] = static_cast<std::uint8_t>(16 + (seed >> 29));  // 16..23
      const std::size_t x = i % 32, y = (i / 32) % 32;
      if (x >= 8 && x < 24 && y >= 8 && y < 24)
        voxels[i] = static_cast<std::uint8_t>(80 + 40 * t);
    }
    d.setVolume(0, t, std::move(v));
  }
  return d;
}

TEST(DefaultSettings, ATimeSeriesGetsOneRangeThatClipsNoTimePoint) {
  const Dataset d = brighteningSeries(5);
  const ChannelSettings first = defaultChannelSettings(d, 0, 0);
  const ChannelSettings later = defaultChannelSettings(d, 0, 3);
  // The same range whichever time point shows: no flicker.
  EXPECT_FLOAT_EQ(first.rangeMin, later.rangeMin);
  EXPECT_FLOAT_EQ(first.rangeMax, later.rangeMax);
  // The brightest time point (240) is not clipped, as time point 0's own
  // levels (its cube at 80) would clip it.
  EXPECT_GE(first.rangeMax, 239.0f);
  EXPECT_LE(autoLevels(d.volume(0, 0)).high, 81.0);
  // The noise floor stays below the range.
  EXPECT_GT(first.rangeMin, 20.0f);
  EXPECT_LT(first.rangeMin, 80.0f);
}

TEST(DefaultSettings, FramingZoomFitsTheForeground) {
  const std::vector<ChannelSettings> channels = {plainChannel()};
  // A box half the volume's size on each axis: zoom 2.
  EXPECT_NEAR(framingZoom(boxDataset(64, 16, 200), channels), 2.0f, 0.1f);
  // Filling the volume: no zoom.
  EXPECT_FLOAT_EQ(framingZoom(boxDataset(64, 32, 200), channels), 1.0f);
  // A speck is not zoomed past 4.
  EXPECT_FLOAT_EQ(framingZoom(boxDataset(64, 4, 200), channels), 4.0f);
  // Nothing above low: no zoom.
  EXPECT_FLOAT_EQ(framingZoom(boxDataset(64, 16, 5), channels), 1.0f);
}

// The 99th percentile of the lit pixels of a 48² preview, as metered.
float meteredLevel(const Dataset& d, const ChannelSettings& s) {
  FrameRequest r;
  r.width = r.height = 48;
  r.jitter = false;
  r.channels.push_back({&d.volume(0), s});
  const Image image = CpuRenderer().render(r);
  std::vector<int> lit;
  for (std::size_t i = 0; i < image.rgba.size(); i += 4) {
    const int v = std::max({image.rgba[i], image.rgba[i + 1], image.rgba[i + 2]});
    if (v > 1)
      lit.push_back(v);
  }
  std::sort(lit.begin(), lit.end());
  return lit.empty() ? 0.0f : static_cast<float>(lit[lit.size() * 99 / 100]) / 255.0f;
}

TEST(DefaultSettings, ExposureBrightensDimChannelsOnly) {
  const Dataset dim = boxDataset(48, 10, 40);  // a faint box: w ≈ 0.11
  std::vector<ChannelSettings> channels = {plainChannel()};
  channels[0].alpha = 0.1f;
  const float before = meteredLevel(dim, channels[0]);
  ASSERT_LT(before, 0.3f);
  exposeChannels(dim, channels);
  EXPECT_GT(channels[0].luminance, 1.5f);
  EXPECT_LE(channels[0].luminance, 10.0f);
  if (channels[0].luminance < 10.0f) {
    EXPECT_NEAR(meteredLevel(dim, channels[0]), 0.8f, 0.06f);
  }

  // A bright channel keeps its luminance.
  const Dataset bright = boxDataset(48, 10, 255);
  std::vector<ChannelSettings> brightChannels = {plainChannel()};
  exposeChannels(bright, brightChannels);
  EXPECT_FLOAT_EQ(brightChannels[0].luminance, 1.0f);
  // An empty channel is left alone rather than amplified noise.
  const Dataset empty = boxDataset(48, 10, 0);
  std::vector<ChannelSettings> emptyChannels = {plainChannel()};
  exposeChannels(empty, emptyChannels);
  EXPECT_FLOAT_EQ(emptyChannels[0].luminance, 1.0f);
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

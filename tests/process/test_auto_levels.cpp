#include "process/AutoLevels.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "process/SampleGenerator.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

// A stack whose truth is known: a share of background voxels with Gaussian
// noise around `level`, the rest foreground spread evenly over [fgLo, fgHi].
struct Synthetic {
  Volume volume;
  std::vector<bool> background;
};

template <typename T>
Synthetic synthetic(double backgroundShare, double level, double sigma, double fgLo, double fgHi,
                    std::uint32_t seed = 1, double clipAt = -1e300) {
  const Extent e{128, 128, 16};
  Synthetic s{Volume::allocate(voxelTypeOf<T>(), e), std::vector<bool>(e.voxelCount())};
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(level, sigma);
  std::uniform_real_distribution<double> fg(fgLo, fgHi), u(0, 1);
  auto data = s.volume.voxels<T>();
  for (std::size_t i = 0; i < data.size(); ++i) {
    s.background[i] = u(rng) < backgroundShare;
    double v = s.background[i] ? std::max(noise(rng), clipAt) : fg(rng);
    if constexpr (!std::is_floating_point_v<T>)
      v = std::clamp(std::round(v), 0.0, 65535.0);
    data[i] = static_cast<T>(v);
  }
  return s;
}

// The share of background voxels at or below low: the noise floor is hidden
// when almost all of it is.
double hiddenBackground(const Synthetic& s, double low) {
  std::size_t below = 0, total = 0;
  for (std::size_t i = 0; i < s.background.size(); ++i) {
    if (!s.background[i])
      continue;
    ++total;
    if (s.volume.valueAt(i % 128, i / 128 % 128, i / (128 * 128)) <= low)
      ++below;
  }
  return static_cast<double>(below) / static_cast<double>(total);
}

TEST(AutoLevels, SparseUint8ChannelPutsTheNoiseFloorBelowLow) {
  const Synthetic s = synthetic<std::uint8_t>(0.95, 20, 4, 60, 220);
  const AutoLevels l = autoLevels(s.volume);
  EXPECT_NEAR(l.background, 20, 0.6);
  EXPECT_NEAR(l.noise, 4, 0.5);
  EXPECT_NEAR(l.low, 32, 2.0);
  EXPECT_GT(hiddenBackground(s, l.low), 0.995);
  // 99.5 % of the foreground (evenly over 60..220) lies below 219.2.
  EXPECT_NEAR(l.high, 219.2, 1.5);
}

TEST(AutoLevels, DenseChannelStillFindsItsDarkBackground) {
  // Mostly foreground: a percentile of all voxels would land inside it.
  const Synthetic s = synthetic<std::uint8_t>(0.35, 30, 5, 70, 250, 2);
  const AutoLevels l = autoLevels(s.volume);
  EXPECT_NEAR(l.background, 30, 1.0);
  EXPECT_NEAR(l.noise, 5, 0.7);
  EXPECT_GT(hiddenBackground(s, l.low), 0.99);
  EXPECT_LT(l.low, 70);  // the foreground stays above
  EXPECT_NEAR(l.high, 249.1, 1.5);
}

TEST(AutoLevels, TwelveBitDataInUint16) {
  const Synthetic s = synthetic<std::uint16_t>(0.9, 400, 30, 800, 4000, 3);
  const AutoLevels l = autoLevels(s.volume);
  EXPECT_NEAR(l.background, 400, 4);
  EXPECT_NEAR(l.noise, 30, 3);
  EXPECT_GT(hiddenBackground(s, l.low), 0.995);
  EXPECT_NEAR(l.high, 3984, 20);
}

TEST(AutoLevels, FloatData) {
  const Synthetic s = synthetic<float>(0.8, 0.1, 0.01, 0.3, 1.0, 4);
  const AutoLevels l = autoLevels(s.volume);
  EXPECT_NEAR(l.background, 0.1, 0.002);
  EXPECT_NEAR(l.noise, 0.01, 0.0015);
  EXPECT_GT(hiddenBackground(s, l.low), 0.995);
  EXPECT_NEAR(l.high, 0.9965, 0.005);
}

TEST(AutoLevels, NoiseClippedAtZero) {
  // No lower half to measure: the upper side of the peak gives σ roughly.
  const Synthetic s = synthetic<std::uint8_t>(0.9, 0, 3, 40, 200, 5, 0.0);
  const AutoLevels l = autoLevels(s.volume);
  EXPECT_GT(hiddenBackground(s, l.low), 0.99);
  EXPECT_LT(l.low, 20);
}

TEST(AutoLevels, SampleDatasetChannels) {
  SampleOptions o;
  o.size = {192, 192, 48};
  const Dataset d = generateSample(o);
  for (std::size_t c = 0; c < d.channelCount(); ++c) {
    SCOPED_TRACE(d.channels()[c].name);
    const Volume& v = d.volume(c);
    const AutoLevels l = autoLevels(v);
    const auto p = v.voxels<std::uint8_t>();
    const std::size_t below = static_cast<std::size_t>(
        std::count_if(p.begin(), p.end(), [&](std::uint8_t x) { return x <= l.low; }));
    // The camera offset (6–8 counts) with its read noise is below low; the
    // stack is mostly dark, and its structures span low..high.
    EXPECT_GT(l.low, 8.0);
    EXPECT_GT(l.noise, 0.5);
    EXPECT_GT(below, p.size() / 3);
    EXPECT_GT(l.high, l.low + 20);
    EXPECT_LE(l.high, *std::max_element(p.begin(), p.end()) + 0.5);
  }
}

TEST(AutoLevels, ConstantAndEmptyVolumes) {
  Volume flat = Volume::allocate(VoxelType::UInt16, {8, 8, 2});
  std::fill(flat.voxels<std::uint16_t>().begin(), flat.voxels<std::uint16_t>().end(), 300);
  const AutoLevels l = autoLevels(flat);
  EXPECT_LT(l.low, l.high);
  EXPECT_NEAR(l.low, 300, 1);
  const AutoLevels none = autoLevels(Volume::allocate(VoxelType::Float32, {0, 0, 0}));
  EXPECT_LT(none.low, none.high);
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

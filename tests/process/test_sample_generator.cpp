#include "process/SampleGenerator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "core/Error.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

SampleOptions small(std::uint64_t seed = 1) {
  SampleOptions o;
  o.size = {128, 128, 40};
  o.seed = seed;
  return o;
}

std::span<const std::uint8_t> voxels(const Dataset& d, std::size_t channel) {
  return d.volume(channel).voxels<std::uint8_t>();
}

bool sameBytes(const Dataset& a, const Dataset& b) {
  if (a.channelCount() != b.channelCount()) {
    return false;
  }
  for (std::size_t c = 0; c < a.channelCount(); ++c) {
    const auto va = voxels(a, c), vb = voxels(b, c);
    if (!std::equal(va.begin(), va.end(), vb.begin(), vb.end())) {
      return false;
    }
  }
  return true;
}

// Intensity statistics of one channel, from its histogram.
struct Stats {
  std::array<std::size_t, 256> histogram{};
  std::size_t count = 0;

  explicit Stats(std::span<const std::uint8_t> v) : count(v.size()) {
    for (std::uint8_t x : v) {
      ++histogram[x];
    }
  }
  int percentile(double p) const {
    std::size_t seen = 0;
    for (int i = 0; i < 256; ++i) {
      seen += histogram[i];
      if (static_cast<double>(seen) >= p / 100.0 * static_cast<double>(count)) {
        return i;
      }
    }
    return 255;
  }
  double fractionAbove(int level) const {
    std::size_t n = 0;
    for (int i = level + 1; i < 256; ++i) {
      n += histogram[i];
    }
    return static_cast<double>(n) / static_cast<double>(count);
  }
};

// Autocorrelation along x, normalised to 1 at lag 0, over the rows of the
// channel that cross bright structure. Each row is high-passed first (minus
// its 9-voxel running mean), so fine periodic detail is not drowned by the
// outline of the bands.
std::vector<double> autocorrelationAlongX(const Volume& v, int maxLag) {
  const Extent e = v.extent();
  const auto data = v.voxels<std::uint8_t>();
  std::vector<double> ac(maxLag + 1, 0.0);
  std::vector<double> row(e.x), detail(e.x);
  const auto n = static_cast<std::ptrdiff_t>(e.x);
  for (std::size_t z = 0; z < e.z; ++z) {
    for (std::size_t y = 0; y < e.y; ++y) {
      for (std::size_t x = 0; x < e.x; ++x) {
        row[x] = data[v.index(x, y, z)];
      }
      if (*std::max_element(row.begin(), row.end()) < 60.0) {
        continue;  // noise only
      }
      for (std::ptrdiff_t x = 0; x < n; ++x) {
        const std::ptrdiff_t lo = std::max<std::ptrdiff_t>(0, x - 4), hi = std::min(n - 1, x + 4);
        double mean = 0.0;
        for (std::ptrdiff_t i = lo; i <= hi; ++i) {
          mean += row[i];
        }
        detail[x] = row[x] - mean / static_cast<double>(hi - lo + 1);
      }
      for (int lag = 0; lag <= maxLag; ++lag) {
        for (std::size_t x = 0; x + lag < e.x; ++x) {
          ac[lag] += detail[x] * detail[x + lag];
        }
      }
    }
  }
  for (int lag = maxLag; lag >= 0; --lag) {
    ac[lag] /= ac[0];
  }
  return ac;
}

TEST(SampleGenerator, HasTheRequestedShapeTypeAndMetadata) {
  SampleOptions o = small();
  o.size = {96, 80, 24};
  o.spacing = {0.4, 0.4, 1.5};
  const Dataset d = generateSample(o);
  ASSERT_EQ(d.channelCount(), 3u);
  EXPECT_EQ(d.frameCount(), 1u);
  EXPECT_EQ(d.type(), VoxelType::UInt8);
  EXPECT_EQ(d.extent(), (Extent{96, 80, 24}));
  const char* names[] = {"Fibres", "Nuclei", "Muscle"};
  for (std::size_t c = 0; c < 3; ++c) {
    const Volume& v = d.volume(c);
    EXPECT_EQ(v.extent(), (Extent{96, 80, 24}));
    EXPECT_EQ(v.spacing(), glm::dvec3(0.4, 0.4, 1.5));
    EXPECT_EQ(v.unit(), "µm");
    EXPECT_EQ(d.channels()[c].name, names[c]);
    ASSERT_TRUE(d.channels()[c].color.has_value());
  }
  EXPECT_EQ(*d.channels()[0].color, glm::vec3(0, 1, 0));  // fibres green as in the paper

  for (std::size_t channels : {1u, 4u}) {
    o.channels = channels;
    const Dataset n = generateSample(o);
    EXPECT_EQ(n.channelCount(), channels);
    EXPECT_EQ(n.channels().back().name, channels == 1 ? "Fibres" : "Tissue");
  }
}

TEST(SampleGenerator, SameSeedGivesIdenticalBytes) {
  EXPECT_TRUE(sameBytes(generateSample(small(7)), generateSample(small(7))));
}

TEST(SampleGenerator, DifferentSeedsGiveDifferentData) {
  const Dataset a = generateSample(small(1));
  const Dataset b = generateSample(small(2));
  for (std::size_t c = 0; c < a.channelCount(); ++c) {
    const auto va = voxels(a, c), vb = voxels(b, c);
    EXPECT_FALSE(std::equal(va.begin(), va.end(), vb.begin())) << "channel " << c;
  }
}

TEST(SampleGenerator, ThreadCountDoesNotChangeTheResult) {
  SampleOptions o = small(3);
  o.channels = 4;
  o.threads = 1;
  const Dataset reference = generateSample(o);
  for (unsigned threads : {2u, 3u, 7u, 0u}) {
    o.threads = threads;
    EXPECT_TRUE(sameBytes(reference, generateSample(o))) << threads << " threads";
  }
}

TEST(SampleGenerator, ChannelContentDoesNotDependOnTheChannelCount) {
  SampleOptions o = small();
  o.channels = 1;
  const Dataset one = generateSample(o);
  o.channels = 4;
  const Dataset four = generateSample(o);
  const auto a = voxels(one, 0), b = voxels(four, 0);
  EXPECT_TRUE(std::equal(a.begin(), a.end(), b.begin(), b.end()));
}

TEST(SampleGenerator, FibresAreSparseAndNucleiDense) {
  SampleOptions o;
  o.size = {256, 256, 80};
  const Dataset d = generateSample(o);
  const Stats fibres(voxels(d, 0)), nuclei(voxels(d, 1));
  // "Well above background": far beyond the noise of the dark level.
  const int level = 40;
  const double sparse = fibres.fractionAbove(level), dense = nuclei.fractionAbove(level);
  EXPECT_GT(sparse, 0.0005);
  EXPECT_LT(sparse, 0.02);
  EXPECT_GT(dense, 0.04);
  EXPECT_GT(dense, 5 * sparse);
}

TEST(SampleGenerator, BackgroundIsDarkAndSignalBright) {
  const Dataset d = generateSample(small());
  for (std::size_t c = 0; c < d.channelCount(); ++c) {
    const Stats s(voxels(d, c));
    SCOPED_TRACE("channel " + std::to_string(c));
    // A dark level above zero (no clipping of the noise) and well below signal.
    EXPECT_GE(s.percentile(1), 1);
    EXPECT_LE(s.percentile(50), 12);
    EXPECT_GE(s.percentile(99.9), 45);
    EXPECT_GT(s.fractionAbove(20), 0.0);
    EXPECT_LT(s.fractionAbove(20), 0.5);  // mostly dark
  }
}

TEST(SampleGenerator, BackgroundCarriesNoise) {
  const Dataset d = generateSample(small());
  // A corner block outside the head: only dark level and noise.
  const Volume& v = d.volume(0);
  double sum = 0, sum2 = 0, n = 0;
  for (std::size_t z = 0; z < 40; ++z) {
    for (std::size_t y = 0; y < 6; ++y) {
      for (std::size_t x = 0; x < 6; ++x) {
        const double value = v.valueAt(x, y, z);
        sum += value;
        sum2 += value * value;
        n += 1;
      }
    }
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_GT(mean, 3.0);
  EXPECT_LT(mean, 12.0);
  EXPECT_GT(sd, 0.8);
  EXPECT_LT(sd, 4.0);
}

// The striation shows as autocorrelation peaks at the sarcomere period (a
// few voxels) and at its double along the bands' axis, which runs roughly
// along x: a repeating pattern, not the single bump any blob gives.
struct Periodicity {
  int period = 0;  // 0: no peak
  double peak = 0.0, second = 0.0;
  bool striated() const { return period > 0 && peak > 0.25 && second > 0.15; }
};

Periodicity periodicityAlongX(const Volume& v) {
  const std::vector<double> ac = autocorrelationAlongX(v, 20);
  Periodicity p;
  for (int lag = 3; lag <= 8; ++lag) {
    if (ac[lag] > ac[lag - 1] && ac[lag] >= ac[lag + 1] && (p.period == 0 || ac[lag] > p.peak)) {
      p.period = lag;
      p.peak = ac[lag];
    }
  }
  if (p.period > 0) {
    p.second = std::max({ac[2 * p.period - 1], ac[2 * p.period], ac[2 * p.period + 1]});
  }
  return p;
}

void expectStriated(const Volume& muscle) {
  const Periodicity p = periodicityAlongX(muscle);
  EXPECT_TRUE(p.striated()) << "period " << p.period << ", peak " << p.peak << ", second "
                            << p.second;
}

TEST(SampleGenerator, MuscleBandsAreStriatedAlongTheirAxis) {
  SampleOptions o;
  o.size = {256, 256, 80};
  const Dataset d = generateSample(o);
  expectStriated(d.volume(2));
  // The measure is not fooled by packed blobs or by fibres.
  EXPECT_FALSE(periodicityAlongX(d.volume(0)).striated());
  EXPECT_FALSE(periodicityAlongX(d.volume(1)).striated());
}

TEST(SampleGenerator, SmallSizesWork) {
  for (const Extent& size :
       {Extent{8, 8, 4}, Extent{1, 1, 1}, Extent{3, 200, 2}, Extent{33, 17, 5}}) {
    SampleOptions o;
    o.size = size;
    o.channels = 4;
    const Dataset d = generateSample(o);
    EXPECT_EQ(d.extent(), size);
    EXPECT_EQ(d.channelCount(), 4u);
  }
}

TEST(SampleGenerator, A64CubeStillShowsEveryKindOfStructure) {
  SampleOptions o;
  o.size = {64, 64, 64};
  const Dataset d = generateSample(o);
  const Stats fibres(voxels(d, 0)), nuclei(voxels(d, 1)), muscle(voxels(d, 2));
  EXPECT_GT(fibres.fractionAbove(40), 0.001);
  EXPECT_LT(fibres.fractionAbove(40), 0.05);
  EXPECT_GT(nuclei.fractionAbove(40), 2 * fibres.fractionAbove(40));
  EXPECT_GT(muscle.percentile(99.9), 40);
  expectStriated(d.volume(2));
}

TEST(SampleGenerator, DefaultSizeHasTheExpectedStructure) {
  const SampleOptions o;
  EXPECT_EQ(o.size, (Extent{512, 512, 160}));
  EXPECT_EQ(o.channels, 3u);
  const Dataset d = generateSample(o);
  EXPECT_EQ(d.extent(), o.size);
  EXPECT_EQ(d.spacing(), glm::dvec3(0.5, 0.5, 2.0));
  const Stats fibres(voxels(d, 0)), nuclei(voxels(d, 1));
  EXPECT_LT(fibres.fractionAbove(40), 0.01);
  EXPECT_GT(nuclei.fractionAbove(40), 10 * fibres.fractionAbove(40));
  EXPECT_GE(fibres.percentile(99.9), 60);
  expectStriated(d.volume(2));
}

TEST(SampleGenerator, RejectsBadOptions) {
  auto expectInvalid = [](const SampleOptions& o) {
    try {
      generateSample(o);
      ADD_FAILURE() << "no error";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::InvalidArgument) << e.what();
    }
  };
  for (const Extent& size : {Extent{0, 8, 8}, Extent{8, 0, 8}, Extent{8, 8, 0},
                             Extent{1u << 17, 1, 1}, Extent{65536, 65536, 65536}}) {
    SampleOptions o;
    o.size = size;
    expectInvalid(o);
  }
  for (std::size_t channels : {0u, 5u}) {
    SampleOptions o = small();
    o.channels = channels;
    expectInvalid(o);
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const glm::dvec3& spacing :
       {glm::dvec3(0, 1, 1), glm::dvec3(1, -1, 1), glm::dvec3(1, 1, nan),
        glm::dvec3(1, 1, std::numeric_limits<double>::infinity())}) {
    SampleOptions o = small();
    o.spacing = spacing;
    expectInvalid(o);
  }
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

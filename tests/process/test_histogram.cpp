#include "process/Histogram.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "process/Gradient.h"
#include "process/HistogramImage.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

template <typename T>
Volume randomVolume(Extent e, std::uint32_t seed, double lo, double hi) {
  Volume v = Volume::allocate(voxelTypeOf<T>(), e);
  v.setSpacing({0.7, 0.7, 3.1});
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(lo, hi);
  for (T& x : v.voxels<T>()) {
    x = std::is_floating_point_v<T> ? static_cast<T>(u(rng)) : static_cast<T>(std::floor(u(rng)));
  }
  return v;
}

// numpy.histogram's rule, written the slow way: the last edge <= v, with
// the right end of the range in the last bin.
std::ptrdiff_t referenceBin(const std::vector<double>& edges, double v) {
  if (v < edges.front() || v > edges.back())
    return -1;
  if (v == edges.back())
    return static_cast<std::ptrdiff_t>(edges.size()) - 2;
  return std::upper_bound(edges.begin(), edges.end(), v) - edges.begin() - 1;
}

// Independent of the library's gradient code: the textbook differences.
double referenceGradient(const Volume& v, std::size_t x, std::size_t y, std::size_t z) {
  const Extent e = v.extent();
  const glm::dvec3 s = v.spacing();
  const auto d = [&](std::size_t i, std::size_t n, double h, auto value) {
    if (n < 2)
      return 0.0;
    if (i == 0)
      return (value(1) - value(0)) / h;
    if (i == n - 1)
      return (value(n - 1) - value(n - 2)) / h;
    return (value(i + 1) - value(i - 1)) / (2.0 * h);
  };
  const double gx = d(x, e.x, s.x, [&](std::size_t j) { return v.valueAt(j, y, z); });
  const double gy = d(y, e.y, s.y, [&](std::size_t j) { return v.valueAt(x, j, z); });
  const double gz = d(z, e.z, s.z, [&](std::size_t j) { return v.valueAt(x, y, j); });
  return std::sqrt(gx * gx + gy * gy + gz * gz);
}

TEST(Binning, LinspaceEdgesAreNumpys) {
  const auto e = linspaceEdges(0.0, 1.0, 256);
  ASSERT_EQ(e.size(), 257u);
  EXPECT_EQ(e[0], 0.0);
  EXPECT_EQ(e[256], 1.0);
  EXPECT_EQ(e[3], 3.0 * (1.0 / 256.0));
  EXPECT_EQ(intensityEdges(VoxelType::UInt8, {})[255], 255.0);
  EXPECT_EQ(intensityEdges(VoxelType::UInt8, {}).back(), 256.0);
  const auto flat = intensityEdges(VoxelType::UInt16, {7, 7});
  EXPECT_EQ(flat.front(), 6.5);
  EXPECT_EQ(flat.back(), 7.5);
}

TEST(Binning, LocatorAgreesWithTheDefinitionOnEdgesAndBetween) {
  std::mt19937 rng(5);
  for (auto [lo, hi] : {std::pair{0.0, 1.0}, {-3.7, 1e4}, {12.0, 4000.0}, {0.1, 0.3}}) {
    const auto edges = linspaceEdges(lo, hi, kHistogramBins);
    const BinLocator bin(edges);
    std::vector<double> probes(edges.begin(), edges.end());
    for (double e : edges) {
      probes.push_back(std::nextafter(e, -1e300));
      probes.push_back(std::nextafter(e, 1e300));
    }
    std::uniform_real_distribution<double> u(lo - 1, hi + 1);
    for (int i = 0; i < 10000; ++i)
      probes.push_back(u(rng));
    probes.push_back(std::nan(""));
    for (double v : probes) {
      ASSERT_EQ(bin(v), std::isnan(v) ? -1 : referenceBin(edges, v))
          << v << " in " << lo << ".." << hi;
    }
  }
}

TEST(Histogram, CountsAddUpToTheVoxelsForEveryType) {
  const Extent e{37, 21, 9};
  const Volume u8 = randomVolume<std::uint8_t>(e, 1, 0, 256);
  const Volume u16 = randomVolume<std::uint16_t>(e, 2, 100, 4096);
  const Volume f32 = randomVolume<float>(e, 3, -2.5, 7.25);
  for (const Volume* v : {&u8, &u16, &f32}) {
    const Histogram1D h = histogram(*v);
    ASSERT_EQ(h.counts.size(), kHistogramBins);
    ASSERT_EQ(h.edges.size(), kHistogramBins + 1);
    EXPECT_EQ(h.total(), v->voxelCount());
    const Histogram2D h2 = histogram2D(*v);
    EXPECT_EQ(h2.total(), v->voxelCount());
    EXPECT_EQ(h2.intensityHistogram().counts, h.counts);
    EXPECT_EQ(h2.intensityEdges, h.edges);
    EXPECT_EQ(h2.range.min, h.range.min);
    EXPECT_EQ(h2.range.max, h.range.max);
  }
}

TEST(Histogram, Uint8HasOneValueABin) {
  const Volume v = randomVolume<std::uint8_t>({50, 40, 3}, 4, 10, 200);
  std::vector<std::uint64_t> expected(256, 0);
  for (std::uint8_t x : v.voxels<std::uint8_t>())
    ++expected[x];
  const Histogram1D h = histogram(v);
  EXPECT_EQ(h.counts, expected);
  const auto p = v.voxels<std::uint8_t>();
  EXPECT_EQ(h.range.min, *std::min_element(p.begin(), p.end()));
  EXPECT_EQ(h.range.max, *std::max_element(p.begin(), p.end()));
}

TEST(Histogram, WideTypesBinOverTheirValueRange) {
  const Volume v = randomVolume<std::uint16_t>({30, 30, 4}, 5, 1000, 1500);
  const auto p = v.voxels<std::uint16_t>();
  const double mn = *std::min_element(p.begin(), p.end()),
               mx = *std::max_element(p.begin(), p.end());
  const Histogram1D h = histogram(v);
  EXPECT_EQ(h.edges.front(), mn);
  EXPECT_EQ(h.edges.back(), mx);
  EXPECT_GT(h.counts.front(), 0u);
  EXPECT_GT(h.counts.back(), 0u);  // the maximum is in the last bin
}

TEST(Histogram, JointHistogramMatchesADirectCount) {
  for (VoxelType type : {VoxelType::UInt8, VoxelType::UInt16, VoxelType::Float32}) {
    const Volume v = visitVoxelType(type, [&](auto tag) {
      return randomVolume<decltype(tag)>({23, 17, 6}, 6, 0, 250);
    });
    const Histogram2D h = histogram2D(v, 3);
    const ValueRange range = valueRange(v);
    const double factor = gradientNormalization(type, range, v.spacing());
    EXPECT_EQ(h.gradientFactor, factor);
    std::vector<std::uint64_t> expected(kHistogramBins * kHistogramBins, 0);
    const Extent e = v.extent();
    for (std::size_t z = 0; z < e.z; ++z) {
      for (std::size_t y = 0; y < e.y; ++y) {
        for (std::size_t x = 0; x < e.x; ++x) {
          const auto i = referenceBin(h.intensityEdges, v.valueAt(x, y, z));
          const auto g =
              referenceBin(h.gradientEdges, std::min(1.0, referenceGradient(v, x, y, z) * factor));
          ASSERT_GE(i, 0);
          ASSERT_GE(g, 0);
          ++expected[static_cast<std::size_t>(g) * kHistogramBins + static_cast<std::size_t>(i)];
        }
      }
    }
    EXPECT_EQ(h.counts, expected) << toString(type);
  }
}

TEST(Histogram, NonFiniteFloatsAreLeftOut) {
  Volume v = randomVolume<float>({10, 10, 2}, 7, 0, 1);
  v.voxels<float>()[3] = std::nanf("");
  v.voxels<float>()[50] = INFINITY;
  const ValueRange r = valueRange(v);
  EXPECT_LT(r.max, 1.0);
  EXPECT_EQ(histogram(v).total(), v.voxelCount() - 2);
}

TEST(HistogramImage, LogScaleWithGradientUpwards) {
  Histogram2D h;
  h.counts.assign(kHistogramBins * kHistogramBins, 0);
  h.counts[0 * kHistogramBins + 10] = 999;   // intensity 10, gradient bin 0
  h.counts[200 * kHistogramBins + 30] = 31;  // intensity 30, gradient bin 200
  const Image image = histogramImage(h, {1.0f, 0.5f, 0.0f});
  ASSERT_EQ(image.width, kHistogramBins);
  ASSERT_EQ(image.height, kHistogramBins);
  const std::uint8_t* full = image.pixel(10, 255);  // the bottom row is gradient 0
  EXPECT_EQ(full[0], 255);
  EXPECT_EQ(full[1], 128);
  EXPECT_EQ(full[2], 0);
  EXPECT_EQ(full[3], 255);
  // log(32) / log(1000) of full brightness: half, where a linear scale
  // would show 3 %.
  EXPECT_EQ(image.pixel(30, 255 - 200)[0], 128);
  EXPECT_EQ(image.pixel(11, 255)[0], 0);
}

TEST(Histogram, EmptyVolume) {
  const Volume v = Volume::allocate(VoxelType::Float32, {0, 3, 3});
  EXPECT_EQ(histogram(v).total(), 0u);
  EXPECT_EQ(histogram2D(v).total(), 0u);
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

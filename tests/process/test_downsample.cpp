// Halving the resolution: each voxel the mean of the voxels it covers, the
// box kept, against a brute-force mean over random data of odd and even
// sizes in every voxel type.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>

#include "process/Downsample.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

template <typename T>
Volume randomVolume(Extent e, std::uint32_t seed, double top) {
  Volume v = Volume::allocate(voxelTypeOf<T>(), e);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> value(0.0, top);
  for (T& x : v.voxels<T>())
    x = static_cast<T>(value(rng));
  v.setSpacing({0.5, 0.7, 2.0});
  v.setUnit("µm");
  return v;
}

// The mean of the distinct voxels of the source that output voxel (x, y, z)
// covers.
double bruteMean(const Volume& v, std::size_t x, std::size_t y, std::size_t z) {
  const Extent e = v.extent();
  double sum = 0.0;
  int n = 0;
  for (std::size_t k = 2 * z; k < std::min(2 * z + 2, e.z); ++k)
    for (std::size_t j = 2 * y; j < std::min(2 * y + 2, e.y); ++j)
      for (std::size_t i = 2 * x; i < std::min(2 * x + 2, e.x); ++i) {
        sum += v.valueAt(i, j, k);
        ++n;
      }
  return sum / static_cast<double>(n);
}

template <typename T>
void checkHalving(Extent e, double top) {
  const Volume source = randomVolume<T>(e, 7, top);
  const Volume half = halveResolution(source, 2);
  const Extent h = half.extent();
  ASSERT_EQ(h.x, (e.x + 1) / 2);
  ASSERT_EQ(h.y, (e.y + 1) / 2);
  ASSERT_EQ(h.z, (e.z + 1) / 2);
  EXPECT_EQ(half.type(), source.type());
  EXPECT_EQ(half.unit(), "µm");
  // The same box: extent × spacing along each axis.
  auto d = [](std::size_t n) { return static_cast<double>(n); };
  EXPECT_NEAR(d(h.x) * half.spacing().x, d(e.x) * 0.5, 1e-9);
  EXPECT_NEAR(d(h.y) * half.spacing().y, d(e.y) * 0.7, 1e-9);
  EXPECT_NEAR(d(h.z) * half.spacing().z, d(e.z) * 2.0, 1e-9);
  std::size_t wrong = 0;
  for (std::size_t z = 0; z < h.z; ++z)
    for (std::size_t y = 0; y < h.y; ++y)
      for (std::size_t x = 0; x < h.x; ++x) {
        const double want = bruteMean(source, x, y, z);
        const double got = half.valueAt(x, y, z);
        const double tolerance = std::is_floating_point_v<T> ? 1e-4 : 0.5 + 1e-9;
        wrong += std::abs(got - want) <= tolerance ? 0 : 1;
      }
  EXPECT_EQ(wrong, 0u);
}

TEST(Downsample, EachVoxelIsTheMeanOfTheVoxelsItCovers) {
  checkHalving<std::uint8_t>({16, 10, 6}, 255.0);
  checkHalving<std::uint8_t>({17, 9, 5}, 255.0);  // odd: the last voxels cover fewer
  checkHalving<std::uint16_t>({13, 12, 3}, 65535.0);
  checkHalving<float>({9, 7, 4}, 10.0);
}

TEST(Downsample, AnAxisOfOneVoxelStaysOne) {
  const Volume plane = randomVolume<std::uint8_t>({8, 6, 1}, 3, 255.0);
  const Volume half = halveResolution(plane);
  EXPECT_EQ(half.extent().z, 1u);
  EXPECT_DOUBLE_EQ(half.spacing().z, 2.0);
  EXPECT_NEAR(half.valueAt(1, 1, 0), bruteMean(plane, 1, 1, 0), 0.5 + 1e-9);
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

#include "process/Random.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

TEST(Random, MatchesTheReferenceGenerators) {
  // splitmix64 from state 0, as published by its author.
  std::uint64_t state = 0;
  EXPECT_EQ(splitmix64(state), 0xE220A8397B1DCDAFull);
  EXPECT_EQ(splitmix64(state), 0x6E789E6AA1B965F4ull);
  // Pinned: these numbers shape every generated sample, so they must not
  // change with the platform, compiler or standard library.
  Rng rng(1);
  EXPECT_EQ(rng.next(), 0xB3F2AF6D0FC710C5ull);
  EXPECT_EQ(rng.next(), 0x853B559647364CEAull);
  EXPECT_EQ(hashCombine(1, 2, 3, 4), 0xD55CCD4AEB3CCAFBull);
}

TEST(Random, SeedsAndStreamsAreIndependent) {
  Rng a(5), b(5), c(6);
  for (int i = 0; i < 100; ++i) {
    const std::uint64_t x = a.next();
    EXPECT_EQ(x, b.next());
    EXPECT_NE(x, c.next());
  }
  EXPECT_NE(hashCombine(1, 0, 0), hashCombine(1, 0, 1));
  EXPECT_NE(hashCombine(1, 1, 0), hashCombine(1, 0, 1));
}

TEST(Random, DistributionsHaveTheRightMoments) {
  Rng rng(42);
  const int n = 200000;
  double su = 0, sn = 0, sn2 = 0, sp = 0, sp2 = 0;
  double lo = 1, hi = 0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform();
    lo = std::min(lo, u);
    hi = std::max(hi, u);
    su += u;
    const double g = rng.normal();
    sn += g;
    sn2 += g * g;
    float a = 0, b = 0;
    rng.normalPair(a, b);
    sp += a + b;
    sp2 += a * a + b * b;
  }
  EXPECT_GE(lo, 0.0);
  EXPECT_LT(hi, 1.0);
  EXPECT_NEAR(su / n, 0.5, 0.005);
  EXPECT_NEAR(sn / n, 0.0, 0.01);
  EXPECT_NEAR(sn2 / n, 1.0, 0.02);
  EXPECT_NEAR(sp / (2 * n), 0.0, 0.01);
  EXPECT_NEAR(sp2 / (2 * n), 1.0, 0.02);
}

TEST(Random, VoxelHashIsUniformAndPositionDependent) {
  double sum = 0;
  int same = 0;
  for (std::uint32_t z = 0; z < 20; ++z) {
    for (std::uint32_t x = 0; x < 500; ++x) {
      const float h = hashToUnit(x, 7, z, 3);
      ASSERT_GE(h, 0.0f);
      ASSERT_LT(h, 1.0f);
      sum += h;
      if (h == hashToUnit(x + 1, 7, z, 3)) {
        ++same;
      }
    }
  }
  EXPECT_NEAR(sum / 10000, 0.5, 0.02);
  EXPECT_LT(same, 5);
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

#include "process/Gradient.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include <glm/geometric.hpp>

#include "process/Histogram.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

// Anisotropic, as confocal stacks are: z four times coarser than x.
const glm::dvec3 kSpacing{0.5, 0.4, 2.0};

template <typename T, typename F>
Volume fill(Extent e, glm::dvec3 spacing, F&& f) {
  Volume v = Volume::allocate(voxelTypeOf<T>(), e);
  v.setSpacing(spacing);
  auto data = v.voxels<T>();
  for (std::size_t z = 0; z < e.z; ++z) {
    for (std::size_t y = 0; y < e.y; ++y) {
      for (std::size_t x = 0; x < e.x; ++x) {
        data[v.index(x, y, z)] = static_cast<T>(
            f(static_cast<double>(x), static_cast<double>(y), static_cast<double>(z)));
      }
    }
  }
  return v;
}

float at(const Volume& v, std::size_t x, std::size_t y, std::size_t z) {
  return v.voxels<float>()[v.index(x, y, z)];
}

// v = 3x + 5y + 7z (voxel indices): the gradient is (3/sx, 5/sy, 7/sz) per
// µm everywhere, edges and corners included, since one-sided differences
// are exact on a plane too.
TEST(Gradient, LinearRampIsExactEverywhereWithAnisotropicSpacing) {
  const Extent e{9, 7, 5};
  const double expected = std::sqrt(std::pow(3 / kSpacing.x, 2) + std::pow(5 / kSpacing.y, 2) +
                                    std::pow(7 / kSpacing.z, 2));
  const auto ramp = [](double x, double y, double z) { return 3 * x + 5 * y + 7 * z; };
  for (VoxelType type : {VoxelType::UInt8, VoxelType::UInt16, VoxelType::Float32}) {
    const Volume v =
        visitVoxelType(type, [&](auto tag) { return fill<decltype(tag)>(e, kSpacing, ramp); });
    const Volume g = gradientMagnitude(v);
    ASSERT_EQ(g.type(), VoxelType::Float32);
    EXPECT_EQ(g.spacing(), kSpacing);
    for (std::size_t z = 0; z < e.z; ++z) {
      for (std::size_t y = 0; y < e.y; ++y) {
        for (std::size_t x = 0; x < e.x; ++x) {
          ASSERT_NEAR(at(g, x, y, z), expected, 1e-5 * expected) << x << "," << y << "," << z;
        }
      }
    }
  }
}

// f = |P|² with P the physical position from a centre: central differences
// are exact on a quadratic, 2P; the one-sided edge difference is
// (f(X + h) − f(X)) / h = 2X + h.
TEST(Gradient, QuadraticBowlMatchesItsDerivativeInsideAndAtTheEdges) {
  const Extent e{12, 10, 8};
  const glm::dvec3 c{5.5, 4.0, 3.0};  // in voxels
  const auto physical = [&](double x, double y, double z) {
    return glm::dvec3((x - c.x) * kSpacing.x, (y - c.y) * kSpacing.y, (z - c.z) * kSpacing.z);
  };
  const Volume v = fill<float>(e, kSpacing, [&](double x, double y, double z) {
    const glm::dvec3 p = physical(x, y, z);
    return p.x * p.x + p.y * p.y + p.z * p.z;
  });
  const Volume g = gradientMagnitude(v);
  const auto component = [&](std::size_t i, std::size_t n, double p, double h) {
    if (i == 0)
      return 2 * p + h;
    if (i == n - 1)
      return 2 * p - h;
    return 2 * p;
  };
  for (std::size_t z = 0; z < e.z; ++z) {
    for (std::size_t y = 0; y < e.y; ++y) {
      for (std::size_t x = 0; x < e.x; ++x) {
        const glm::dvec3 p = physical(double(x), double(y), double(z));
        const double gx = component(x, e.x, p.x, kSpacing.x);
        const double gy = component(y, e.y, p.y, kSpacing.y);
        const double gz = component(z, e.z, p.z, kSpacing.z);
        const double expected = std::sqrt(gx * gx + gy * gy + gz * gz);
        ASSERT_NEAR(at(g, x, y, z), expected, 1e-4 * (1 + expected)) << x << "," << y << "," << z;
      }
    }
  }
}

// A sphere as a distance field, v = |P| µm (× 10 in uint16): the gradient
// magnitude is 1 per µm everywhere but at the centre; central differences
// are close to it away from the centre, in every direction despite z
// being coarser.
TEST(Gradient, SphereDistanceFieldHasUnitGradientInEveryDirection) {
  const Extent e{80, 80, 24};
  const glm::dvec3 c{39.5, 39.5, 11.5};
  const Volume v = fill<std::uint16_t>(e, kSpacing, [&](double x, double y, double z) {
    const glm::dvec3 p((x - c.x) * kSpacing.x, (y - c.y) * kSpacing.y, (z - c.z) * kSpacing.z);
    return std::round(1000.0 * glm::length(p));
  });
  const Volume g = gradientMagnitude(v);
  int checked = 0;
  for (std::size_t z = 1; z + 1 < e.z; ++z) {
    for (std::size_t y = 1; y + 1 < e.y; ++y) {
      for (std::size_t x = 1; x + 1 < e.x; ++x) {
        const glm::dvec3 p((double(x) - c.x) * kSpacing.x, (double(y) - c.y) * kSpacing.y,
                           (double(z) - c.z) * kSpacing.z);
        if (glm::length(p) < 12.0)
          continue;  // curvature error ~ (h / r)²
        ASSERT_NEAR(at(g, x, y, z), 1000.0, 20.0) << x << "," << y << "," << z;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 10000);
}

TEST(Gradient, OneVoxelAxisHasNoDerivative) {
  const Volume v =
      fill<float>({6, 1, 1}, {2.0, 1.0, 1.0}, [](double x, double, double) { return 4 * x; });
  const Volume g = gradientMagnitude(v);
  for (std::size_t x = 0; x < 6; ++x)
    EXPECT_FLOAT_EQ(at(g, x, 0, 0), 2.0f);
}

TEST(Gradient, NormalizationIsTheValueSpanPerSmallestVoxel) {
  EXPECT_DOUBLE_EQ(gradientNormalization(VoxelType::UInt8, {3, 40}, kSpacing), 0.4 / 255.0);
  EXPECT_DOUBLE_EQ(gradientNormalization(VoxelType::UInt16, {100, 4100}, kSpacing), 0.4 / 4000.0);
  EXPECT_DOUBLE_EQ(gradientNormalization(VoxelType::Float32, {-1, 1}, {1, 1, 1}), 0.5);
  EXPECT_EQ(gradientNormalization(VoxelType::Float32, {2, 2}, kSpacing), 0.0);

  // A step over the full span from one voxel to the next: g = 0.5 beside it.
  const Volume step = fill<std::uint8_t>(
      {8, 3, 3}, kSpacing, [](double x, double, double) { return x < 4 ? 0.0 : 255.0; });
  GradientOptions o;
  o.normalized = true;
  const Volume g = gradientMagnitude(step, o);
  // x is 0.5 µm, the smallest spacing 0.4: 255 / (2 · 0.5) · 0.4 / 255.
  EXPECT_FLOAT_EQ(at(g, 3, 1, 1), 0.4f);
  EXPECT_FLOAT_EQ(at(g, 4, 1, 1), 0.4f);
  EXPECT_FLOAT_EQ(at(g, 0, 1, 1), 0.0f);
  // Values are clamped to 1.
  const Volume spikes = fill<std::uint8_t>({8, 3, 3}, {0.1, 1, 1}, [](double x, double, double) {
    return static_cast<int>(x) % 2 ? 255.0 : 0.0;
  });
  const Volume gs = gradientMagnitude(spikes, o);
  for (float x : gs.voxels<float>())
    EXPECT_LE(x, 1.0f);
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

// Masks from meshes (process/Voxelize.h) against analytic inside tests: the
// shapes' own geometry, a brute-force winding number and a ray-parity count.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "core/Error.h"
#include "core/WorldFrame.h"
#include "process/Voxelize.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

constexpr double kPi = std::numbers::pi;
// Relative slack for the single-precision vertices of the shapes.
constexpr double kEps = 1e-5;

VoxelGrid gridOf(Extent e, glm::dvec3 spacing, Placement placement = {}) {
  return {e, voxelToWorld(e, spacing, placement)};
}

glm::dvec3 centreOf(const VoxelGrid& g, std::size_t i, std::size_t j, std::size_t k) {
  return glm::dvec3(g.voxelToWorld * glm::dvec4(static_cast<double>(i), static_cast<double>(j),
                                                static_cast<double>(k), 1.0));
}

std::uint8_t at(const Volume& v, std::size_t i, std::size_t j, std::size_t k) {
  return v.voxels<std::uint8_t>()[v.index(i, j, k)];
}

// 1 inside, 0 outside, -1 too near the surface to say (the mesh's facets lie
// between the analytic surface and a slightly smaller one).
using Oracle = std::function<int(const glm::dvec3& local)>;

// The ellipsoid of makeShape, in its own frame: inscribed in the ellipsoid
// of semi-axes r, its facets (angular steps of π/48) hold the one scaled by
// cos(π/48).
Oracle ellipsoidOracle(glm::dvec3 r) {
  const double inner = std::cos(kPi / 48.0);
  return [=](const glm::dvec3& p) {
    const double q = glm::length(p / r);
    return q < inner - kEps ? 1 : q > 1.0 + kEps ? 0 : -1;
  };
}
Oracle boxOracle(glm::dvec3 h) {
  return [=](const glm::dvec3& p) {
    const glm::dvec3 q = glm::abs(p) / h;
    const double m = std::max({q.x, q.y, q.z});
    return m < 1.0 - kEps ? 1 : m > 1.0 + kEps ? 0 : -1;
  };
}
// An elliptic cylinder along z, its rim a regular 96-gon.
Oracle cylinderOracle(glm::dvec3 r) {
  const double inner = std::cos(kPi / 96.0);
  return [=](const glm::dvec3& p) {
    const double q = glm::length(glm::dvec2(p.x / r.x, p.y / r.y));
    const double z = std::abs(p.z) / r.z;
    if (q < inner - kEps && z < 1.0 - kEps)
      return 1;
    return q > 1.0 + kEps || z > 1.0 + kEps ? 0 : -1;
  };
}

struct Agreement {
  std::size_t checked = 0, wrong = 0, inside = 0;
};

// Compares the mask with the oracle at every voxel centre it decides;
// `toLocal` maps world points into the oracle's frame.
Agreement compare(const Volume& mask, const VoxelGrid& g, const Oracle& oracle,
                  const glm::dmat4& toLocal = glm::dmat4(1.0)) {
  Agreement a;
  const Extent e = g.extent;
  for (std::size_t k = 0; k < e.z; ++k) {
    for (std::size_t j = 0; j < e.y; ++j) {
      for (std::size_t i = 0; i < e.x; ++i) {
        const glm::dvec3 local = glm::dvec3(toLocal * glm::dvec4(centreOf(g, i, j, k), 1.0));
        const int expected = oracle(local);
        if (expected < 0)
          continue;
        ++a.checked;
        a.inside += expected == 1 ? 1 : 0;
        if (at(mask, i, j, k) != expected)
          ++a.wrong;
      }
    }
  }
  return a;
}

glm::dmat4 translation(glm::dvec3 t) {
  return glm::translate(glm::dmat4(1.0), t);
}

TEST(Voxelize, AnalyticShapesAreExactAtEveryResolutionAndSpacing) {
  struct Case {
    ShapeKind kind;
    glm::dvec3 size;
  };
  const Case shapes[] = {{ShapeKind::Ellipsoid, {9.0, 7.0, 11.0}},
                         {ShapeKind::Box, {8.3, 6.1, 9.7}},
                         {ShapeKind::Cylinder, {7.5, 9.1, 10.3}}};
  const glm::dvec3 spacings[] = {{0.3, 0.3, 1.1}, {0.25, 0.25, 0.25}, {0.7, 0.45, 0.9}};
  const glm::dvec3 centre(6.37, 5.91, 7.23);  // not on the voxel lattice
  for (const Case& c : shapes) {
    const MeshInsideTest test(makeShape(c.kind, glm::vec3(c.size)));
    ASSERT_TRUE(test.closed());
    const glm::dvec3 r = 0.5 * c.size;
    const Oracle oracle = c.kind == ShapeKind::Ellipsoid ? ellipsoidOracle(r)
                          : c.kind == ShapeKind::Box     ? boxOracle(r)
                                                         : cylinderOracle(r);
    for (const glm::dvec3& s : spacings) {
      const Extent e{static_cast<std::size_t>(std::ceil(13.0 / s.x)),
                     static_cast<std::size_t>(std::ceil(12.0 / s.y)),
                     static_cast<std::size_t>(std::ceil(15.0 / s.z))};
      const VoxelGrid g = gridOf(e, s);
      const Volume mask = voxelize(test, translation(centre), g);
      ASSERT_EQ(mask.extent(), e);
      EXPECT_EQ(mask.type(), VoxelType::UInt8);
      EXPECT_DOUBLE_EQ(mask.spacing().z, s.z);
      const Agreement a = compare(mask, g, oracle, translation(-centre));
      EXPECT_EQ(a.wrong, 0u) << "shape " << static_cast<int>(c.kind) << " spacing " << s.x << ","
                             << s.y << "," << s.z;
      EXPECT_GT(a.inside, 1000u);
      EXPECT_GT(a.checked, a.inside + 1000u);
    }
  }
}

// An octahedron with five of its six corners on voxel centres (the sixth
// off the lattice, so that entries and exits are not alike): columns run
// exactly through its corners and along its edges, so that many crossings
// are ties that the rule must count once.
TEST(Voxelize, ColumnsThroughCornersAndEdgesCountOnce) {
  TriangleMesh m;
  const glm::vec3 c(10.0f, 9.0f, 8.0f), h(6.0f, 5.0f, 4.0f);
  m.positions = {c + glm::vec3(h.x, 0, 0), c - glm::vec3(h.x, -0.37f, 0.29f),
                 c + glm::vec3(0, h.y, 0), c - glm::vec3(0, h.y, 0),
                 c + glm::vec3(0, 0, h.z), c - glm::vec3(0, 0, h.z)};
  for (std::uint32_t x : {0u, 1u}) {
    for (std::uint32_t y : {2u, 3u}) {
      for (std::uint32_t z : {4u, 5u}) {
        // Outward (counter-clockwise seen from outside) for an odd count of
        // positive corners.
        const bool keep = ((x == 0) + (y == 2) + (z == 4)) % 2 == 1;
        m.triangles.push_back(keep ? std::array{x, y, z} : std::array{x, z, y});
      }
    }
  }
  const MeshInsideTest test(m);
  ASSERT_TRUE(test.closed());
  const VoxelGrid g = gridOf({21, 19, 17}, {1.0, 1.0, 1.0});
  const Volume mask = voxelize(test, glm::dmat4(1.0), g);
  // Convex: inside when behind every face's plane.
  const Oracle oracle = [&](const glm::dvec3& p) {
    double worst = -1e300;
    for (const auto& t : m.triangles) {
      const glm::dvec3 a(m.positions[t[0]]), b(m.positions[t[1]]), d(m.positions[t[2]]);
      const glm::dvec3 n = glm::normalize(glm::cross(b - a, d - a));
      worst = std::max(worst, glm::dot(n, p - a));
    }
    return worst < -1e-6 ? 1 : worst > 1e-6 ? 0 : -1;
  };
  const Agreement a = compare(mask, g, oracle);
  EXPECT_EQ(a.wrong, 0u);
  EXPECT_GT(a.inside, 120u);
  // A box whose faces' diagonals pass through columns.
  const MeshInsideTest box(makeShape(ShapeKind::Box, {10.0f, 10.0f, 10.0f}));
  const Volume boxMask = voxelize(box, translation({8.5, 7.5, 8.5}), g);
  EXPECT_EQ(compare(boxMask, g, boxOracle({5.0, 5.0, 5.0}), translation({-8.5, -7.5, -8.5})).wrong,
            0u);
}

TEST(Voxelize, RotatedScaledMovedMeshOnARotatedGridMatchesTheShapeMadeInPlace) {
  const glm::dvec3 size(8.0, 5.0, 6.0);
  const TriangleMesh shape = makeShape(ShapeKind::Ellipsoid, glm::vec3(size));
  // The mesh's placement: scaled, turned, moved.
  glm::dmat4 place = translation({7.1, 6.2, 8.3});
  place = glm::rotate(place, glm::radians(30.0), glm::normalize(glm::dvec3(1, 2, 3)));
  place = glm::scale(place, glm::dvec3(1.2, 0.8, 1.1));
  // A grid turned and offset in the world.
  Placement gp;
  gp.offset = {0.4, -0.3, 0.2};
  gp.rotation = {10.0, -20.0, 35.0};
  const VoxelGrid g = gridOf({48, 44, 20}, {0.3, 0.3, 0.8}, gp);

  const MeshInsideTest test(shape);
  const Volume moved = voxelize(test, place, g);
  TriangleMesh baked = shape;
  for (glm::vec3& p : baked.positions)
    p = glm::vec3(place * glm::dvec4(glm::dvec3(p), 1.0));
  const Volume inPlace = voxelize(MeshInsideTest(baked), glm::dmat4(1.0), g);

  const Oracle oracle = ellipsoidOracle(0.5 * size);
  const Agreement a = compare(moved, g, oracle, glm::inverse(place));
  EXPECT_EQ(a.wrong, 0u);
  EXPECT_GT(a.inside, 1500u);
  EXPECT_EQ(compare(inPlace, g, oracle, glm::inverse(place)).wrong, 0u);
  std::size_t differ = 0;
  for (std::size_t n = 0; n < moved.voxelCount(); ++n)
    differ += moved.voxels<std::uint8_t>()[n] != inPlace.voxels<std::uint8_t>()[n] ? 1 : 0;
  EXPECT_EQ(differ, 0u);
}

TEST(Voxelize, InsideOutAndPartlyFlippedMeshesGiveTheSameMask) {
  const TriangleMesh shape = makeShape(ShapeKind::Ellipsoid, {9.0f, 7.0f, 5.0f});
  const VoxelGrid g = gridOf({40, 36, 20}, {0.3, 0.3, 0.4});
  const glm::dmat4 place = translation({6.0, 5.4, 4.1});
  const Volume reference = voxelize(MeshInsideTest(shape), place, g);

  TriangleMesh insideOut = shape;
  for (auto& t : insideOut.triangles)
    std::swap(t[1], t[2]);
  TriangleMesh someFlipped = shape;
  std::mt19937 random(3);
  std::size_t flipped = 0;
  for (auto& t : someFlipped.triangles) {
    if (random() % 10 == 0) {
      std::swap(t[0], t[1]);
      ++flipped;
    }
  }
  ASSERT_GT(flipped, 500u);
  const MeshInsideTest inverted(insideOut), repaired(someFlipped);
  EXPECT_TRUE(inverted.closed());
  EXPECT_EQ(inverted.flippedTriangles(), 0u);  // consistent, only inward
  EXPECT_TRUE(repaired.closed());
  EXPECT_EQ(repaired.flippedTriangles(), flipped);
  // Inward: the winding number is -1 inside.
  EXPECT_NEAR(inverted.windingNumber(place, {6.0, 5.4, 4.1}), -1.0, 1e-9);
  const Volume a = voxelize(inverted, place, g), b = voxelize(repaired, place, g);
  EXPECT_TRUE(std::equal(a.bytes().begin(), a.bytes().end(), reference.bytes().begin()));
  EXPECT_TRUE(std::equal(b.bytes().begin(), b.bytes().end(), reference.bytes().begin()));
}

TEST(Voxelize, NestedShellsOfOppositeOrientationMakeAHollow) {
  const TriangleMesh outer = makeShape(ShapeKind::Ellipsoid, {10.0f, 10.0f, 10.0f});
  TriangleMesh shells = outer;
  const TriangleMesh inner = makeShape(ShapeKind::Ellipsoid, {5.0f, 5.0f, 5.0f});
  const auto base = static_cast<std::uint32_t>(shells.positions.size());
  shells.positions.insert(shells.positions.end(), inner.positions.begin(), inner.positions.end());
  shells.normals.insert(shells.normals.end(), inner.normals.begin(), inner.normals.end());
  TriangleMesh same = shells;
  for (auto t : inner.triangles) {
    same.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
    shells.triangles.push_back({t[0] + base, t[2] + base, t[1] + base});  // facing in
  }
  const VoxelGrid g = gridOf({32, 32, 32}, {0.4, 0.4, 0.4});
  const glm::dmat4 place = translation({6.2, 6.2, 6.2});
  const Volume hollow = voxelize(MeshInsideTest(shells), place, g);
  const Volume solid = voxelize(MeshInsideTest(same), place, g);
  const Oracle outerIn = ellipsoidOracle({5, 5, 5}), innerIn = ellipsoidOracle({2.5, 2.5, 2.5});
  const Oracle shell = [&](const glm::dvec3& p) {
    const int o = outerIn(p), i = innerIn(p);
    return o < 0 || i < 0 ? -1 : (o == 1 && i == 0) ? 1 : 0;
  };
  const Agreement a = compare(hollow, g, shell, glm::inverse(place));
  EXPECT_EQ(a.wrong, 0u);
  EXPECT_EQ(compare(solid, g, outerIn, glm::inverse(place)).wrong, 0u);
  EXPECT_EQ(at(hollow, 15, 15, 15), 0);
  EXPECT_EQ(at(solid, 15, 15, 15), 1);
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

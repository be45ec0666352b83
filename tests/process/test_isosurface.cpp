// Marching cubes against analytic shapes: spheres of known area and volume,
// every cube case closed with the topology of its corners, objects on the
// border closed there, label objects apart; and the smoothing and
// decimation that follow it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

#include <glm/geometric.hpp>

#include "core/WorldFrame.h"
#include "process/Isosurface.h"
#include "process/MeshProcessing.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

constexpr double kPi = std::numbers::pi;

// A float volume whose value at each voxel is radius - distance to `centre`
// (µm): a smooth radial profile with the sphere at level 0.
Volume sphereVolume(Extent e, glm::dvec3 spacing, glm::dvec3 centre, double radius) {
  Volume v = Volume::allocate(VoxelType::Float32, e);
  v.setSpacing(spacing);
  auto voxels = v.voxels<float>();
  for (std::size_t z = 0; z < e.z; ++z)
    for (std::size_t y = 0; y < e.y; ++y)
      for (std::size_t x = 0; x < e.x; ++x) {
        const glm::dvec3 p = glm::dvec3(x, y, z) * spacing;
        voxels[v.index(x, y, z)] = static_cast<float>(radius - glm::length(p - centre));
      }
  return v;
}

IsosurfaceOptions worldOptions(const Volume& v, double threshold) {
  IsosurfaceOptions o;
  o.threshold = threshold;
  o.voxelToWorld = voxelToWorld(v.extent(), v.spacing(), {});
  return o;
}

struct SphereCase {
  double radius;
  glm::dvec3 spacing;
};

class IsosurfaceSphere : public ::testing::TestWithParam<SphereCase> {};

TEST_P(IsosurfaceSphere, AreaAndVolumeWithinOnePercentAndWatertight) {
  const auto [r, s] = GetParam();
  const glm::dvec3 size(2.0 * r + 4.0);
  const Extent e{static_cast<std::size_t>(size.x / s.x) + 1,
                 static_cast<std::size_t>(size.y / s.y) + 1,
                 static_cast<std::size_t>(size.z / s.z) + 1};
  const glm::dvec3 centre = 0.5 * size + glm::dvec3(0.137, -0.071, 0.052);
  const Volume v = sphereVolume(e, s, centre, r);
  const TriangleMesh mesh = isosurface(v, worldOptions(v, 0.0));
  ASSERT_FALSE(mesh.triangles.empty());
  EXPECT_NEAR(meshArea(mesh), 4.0 * kPi * r * r, 0.01 * 4.0 * kPi * r * r);
  EXPECT_NEAR(meshVolume(mesh), 4.0 / 3.0 * kPi * r * r * r, 0.01 * 4.0 / 3.0 * kPi * r * r * r);
  EXPECT_TRUE(meshIsClosed(mesh));
  EXPECT_EQ(eulerCharacteristic(mesh), 2);
  // Vertices on the sphere, normals outward along the radius.
  double worstRadius = 0.0, worstNormal = 1.0;
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    const glm::dvec3 d = glm::dvec3(mesh.positions[i]) - centre;
    worstRadius = std::max(worstRadius, std::abs(glm::length(d) - r));
    worstNormal = std::min(worstNormal, glm::dot(glm::normalize(d), glm::dvec3(mesh.normals[i])));
  }
  EXPECT_LT(worstRadius, 0.05 * std::max({s.x, s.y, s.z}));
  EXPECT_GT(worstNormal, 0.99);
}

// Radii of at least 8 voxels along every axis: the chords of a smaller
// sphere's triangles cut off more than 1 % of its volume.
INSTANTIATE_TEST_SUITE_P(RadiiAndSpacings, IsosurfaceSphere,
                         ::testing::Values(SphereCase{8.0, {1.0, 1.0, 1.0}},
                                           SphereCase{10.0, {1.0, 1.0, 1.0}},
                                           SphereCase{10.0, {0.5, 0.5, 1.5}},
                                           SphereCase{8.0, {0.3, 0.4, 0.8}},
                                           SphereCase{20.0, {0.6, 0.6, 2.0}}));

TEST(Isosurface, IntegerVoxelsAndAPlacementLandWhereTheWorldFrameSays) {
  // uint16: 1000 + 100 (r - d), threshold 1000, on a rotated, offset stack.
  const Extent e{40, 36, 30};
  const glm::dvec3 s(0.5, 0.5, 0.8), centre(10.0, 9.0, 11.0);
  const double r = 7.0;
  Volume v = Volume::allocate(VoxelType::UInt16, e);
  v.setSpacing(s);
  for (std::size_t z = 0; z < e.z; ++z)
    for (std::size_t y = 0; y < e.y; ++y)
      for (std::size_t x = 0; x < e.x; ++x) {
        const double d = glm::length(glm::dvec3(x, y, z) * s - centre);
        v.voxels<std::uint16_t>()[v.index(x, y, z)] =
            static_cast<std::uint16_t>(std::lround(std::max(0.0, 1000.0 + 100.0 * (r - d))));
      }
  const Placement placement{{5.0, -3.0, 2.0}, {0.0, 30.0, 10.0}};
  IsosurfaceOptions o;
  o.threshold = 1000.0;
  o.voxelToWorld = voxelToWorld(e, s, placement);
  const TriangleMesh mesh = isosurface(v, o);
  EXPECT_TRUE(meshIsClosed(mesh));
  EXPECT_NEAR(meshVolume(mesh), 4.0 / 3.0 * kPi * r * r * r, 0.01 * 4.0 / 3.0 * kPi * r * r * r);
  const glm::dvec3 want(o.voxelToWorld * glm::dvec4(centre / s, 1.0));
  glm::dvec3 mean(0.0);
  for (const glm::vec3& p : mesh.positions)
    mean += glm::dvec3(p);
  mean /= static_cast<double>(mesh.positions.size());
  EXPECT_LT(glm::length(mean - want), 0.05);
  for (std::size_t i = 0; i < mesh.positions.size(); i += 17)
    EXPECT_GT(glm::dot(glm::dvec3(mesh.normals[i]), glm::dvec3(mesh.positions[i]) - want), 0.0);
}

// The inside corners of a case in groups joined through cube edges.
int faceConnectedGroups(int code) {
  int groups = 0, seen = 0;
  for (int c = 0; c < 8; ++c) {
    if (!((code >> c) & 1) || ((seen >> c) & 1))
      continue;
    ++groups;
    int stack[8], n = 0;
    stack[n++] = c;
    seen |= 1 << c;
    while (n > 0) {
      const int at = stack[--n];
      for (int axis = 0; axis < 3; ++axis) {
        const int other = at ^ (1 << axis);
        if (((code >> other) & 1) && !((seen >> other) & 1)) {
          seen |= 1 << other;
          stack[n++] = other;
        }
      }
    }
  }
  return groups;
}

TEST(Isosurface, EveryCubeCaseIsClosedWithTheTopologyOfItsCorners) {
  // All 256 cases of one cube (a 2×2×2 volume, the outside beyond it).
  for (int code = 0; code < 256; ++code) {
    Volume v = Volume::zeros(VoxelType::UInt8, {2, 2, 2});
    for (int c = 0; c < 8; ++c)
      v.voxels<std::uint8_t>()[v.index(c & 1, (c >> 1) & 1, (c >> 2) & 1)] =
          static_cast<std::uint8_t>(((code >> c) & 1) * 200 + 10);
    const TriangleMesh mesh = isosurface(v, worldOptions(v, 100.0));
    if (code == 0) {
      EXPECT_TRUE(mesh.triangles.empty());
      continue;
    }
    EXPECT_TRUE(meshIsClosed(mesh)) << "case " << code;
    EXPECT_EQ(eulerCharacteristic(mesh), 2 * faceConnectedGroups(code)) << "case " << code;
    EXPECT_GT(meshVolume(mesh), 0.0) << "case " << code;
  }
}

TEST(Isosurface, TheCaseTableUsesEachCrossedEdgeOfTheCube) {
  const auto& cases = isosurfaceCases();
  for (int code = 0; code < 256; ++code) {
    int uses[12] = {};
    for (int t = 0; t < cases[static_cast<std::size_t>(code)].triangleCount; ++t)
      for (std::uint8_t e : cases[static_cast<std::size_t>(code)].triangles[t])
        ++uses[e];
    for (int e = 0; e < 12; ++e) {
      const auto ends = isosurfaceEdgeCorners(e);
      const bool crossed = ((code >> ends[0]) & 1) != ((code >> ends[1]) & 1);
      EXPECT_EQ(uses[e] > 0, crossed) << "case " << code << " edge " << e;
    }
  }
}

TEST(Isosurface, RandomVolumesAndExactHitsStayWatertight) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 6; ++trial) {
    Volume v = Volume::allocate(VoxelType::UInt8, {19, 14, 11});
    // Values 0..2 with threshold 1: many voxels exactly at the threshold.
    for (auto& x : v.voxels<std::uint8_t>())
      x = static_cast<std::uint8_t>(trial % 2 == 0 ? rng() % 3 : rng() % 256);
    const TriangleMesh mesh = isosurface(v, worldOptions(v, trial % 2 == 0 ? 1.0 : 127.5));
    ASSERT_FALSE(mesh.triangles.empty());
    EXPECT_TRUE(meshIsClosed(mesh)) << "trial " << trial;
    EXPECT_EQ(eulerCharacteristic(mesh) % 2, 0);
    EXPECT_GT(meshVolume(mesh), 0.0);
  }
}

TEST(Isosurface, AnObjectOnTheBorderClosesOnTheVolumesBox) {
  // A sphere centred on the first voxel: an eighth of it is in the volume.
  const glm::dvec3 s(1.0, 1.0, 2.0);
  const Volume v = sphereVolume({20, 20, 10}, s, {0.0, 0.0, 0.0}, 12.0);
  const TriangleMesh mesh = isosurface(v, worldOptions(v, 0.0));
  EXPECT_TRUE(meshIsClosed(mesh));
  EXPECT_EQ(eulerCharacteristic(mesh), 2);
  const MeshBounds b = meshBounds(mesh);
  EXPECT_FLOAT_EQ(b.min.x, -0.5f);
  EXPECT_FLOAT_EQ(b.min.y, -0.5f);
  EXPECT_FLOAT_EQ(b.min.z, -1.0f);  // half a voxel of 2 µm
  // An eighth of the sphere, and the half-voxel slabs out to the box faces.
  const double eighth = kPi / 6.0 * 12.0 * 12.0 * 12.0;
  const double quarterDisc = kPi / 4.0 * 12.0 * 12.0;
  const double slabs = quarterDisc * (0.5 + 0.5 + 1.0);
  EXPECT_NEAR(meshVolume(mesh), eighth + slabs, 0.03 * (eighth + slabs));
  // A volume inside everywhere is its box.
  Volume full = Volume::allocate(VoxelType::UInt8, {3, 4, 5});
  for (auto& x : full.voxels<std::uint8_t>())
    x = 9;
  const TriangleMesh box = isosurface(full, worldOptions(full, 9.0));
  EXPECT_TRUE(meshIsClosed(box));
  EXPECT_EQ(eulerCharacteristic(box), 2);
  const MeshBounds bb = meshBounds(box);
  EXPECT_EQ(bb.min, glm::vec3(-0.5f));
  EXPECT_EQ(bb.max, glm::vec3(2.5f, 3.5f, 4.5f));
}

TEST(Isosurface, TwoLabelsGiveTwoSurfaces) {
  // Two touching balls labelled 1 and 2 in a uint16 label volume.
  const Extent e{48, 30, 30};
  Volume v = Volume::zeros(VoxelType::UInt16, e);
  const glm::dvec3 c1(14.0, 15.0, 15.0), c2(30.0, 15.0, 15.0);
  for (std::size_t z = 0; z < e.z; ++z)
    for (std::size_t y = 0; y < e.y; ++y)
      for (std::size_t x = 0; x < e.x; ++x) {
        const glm::dvec3 p(x, y, z);
        auto& voxel = v.voxels<std::uint16_t>()[v.index(x, y, z)];
        if (glm::length(p - c1) <= 9.0)
          voxel = 1;
        else if (glm::length(p - c2) <= 8.0)
          voxel = 2;
      }
  for (const auto& [label, centre, radius] : {std::tuple{1.0, c1, 9.0}, std::tuple{2.0, c2, 8.0}}) {
    IsosurfaceOptions o = worldOptions(v, 0.0);
    o.label = label;
    const TriangleMesh mesh = isosurface(v, o);
    EXPECT_TRUE(meshIsClosed(mesh)) << label;
    EXPECT_EQ(eulerCharacteristic(mesh), 2) << label;
    const double want = 4.0 / 3.0 * kPi * radius * radius * radius;
    EXPECT_NEAR(meshVolume(mesh), want, 0.04 * want) << label;
    glm::dvec3 mean(0.0);
    for (const glm::vec3& p : mesh.positions)
      mean += glm::dvec3(p);
    mean /= static_cast<double>(mesh.positions.size());
    EXPECT_LT(glm::length(mean - centre), 0.3) << label;
  }
  IsosurfaceOptions none = worldOptions(v, 0.0);
  none.label = 3.0;
  EXPECT_TRUE(isosurface(v, none).triangles.empty());
}

TEST(Isosurface, SameMeshWhateverTheThreadCount) {
  const Volume v = sphereVolume({30, 31, 47}, {1.0, 1.0, 0.5}, {15.0, 15.0, 12.0}, 9.0);
  IsosurfaceOptions o = worldOptions(v, 0.0);
  o.threads = 1;
  const TriangleMesh one = isosurface(v, o);
  o.threads = 5;
  const TriangleMesh five = isosurface(v, o);
  EXPECT_EQ(one.positions, five.positions);
  EXPECT_EQ(one.normals, five.normals);
  EXPECT_EQ(one.triangles, five.triangles);
}

TEST(Isosurface, AMirroringMatrixKeepsTheSurfaceOutward) {
  const Volume v = sphereVolume({24, 24, 24}, {1.0, 1.0, 1.0}, {12.0, 12.0, 12.0}, 8.0);
  IsosurfaceOptions o = worldOptions(v, 0.0);
  o.voxelToWorld = glm::dmat4(glm::dvec4(-1, 0, 0, 0), glm::dvec4(0, 1, 0, 0),
                              glm::dvec4(0, 0, 1, 0), glm::dvec4(0, 0, 0, 1));
  const TriangleMesh mesh = isosurface(v, o);
  EXPECT_TRUE(meshIsClosed(mesh));
  EXPECT_GT(meshVolume(mesh), 0.0);
  const glm::dvec3 centre(-12.0, 12.0, 12.0);
  for (std::size_t i = 0; i < mesh.positions.size(); i += 13)
    EXPECT_GT(glm::dot(glm::dvec3(mesh.normals[i]), glm::dvec3(mesh.positions[i]) - centre), 0.0);
}

TEST(Isosurface, ReportsProgressAndStopsWhenCancelled) {
  const Volume v = sphereVolume({20, 20, 40}, {1.0, 1.0, 1.0}, {10.0, 10.0, 20.0}, 8.0);
  double last = 0.0;
  Task task([&](double f) { last = f; });
  isosurface(v, worldOptions(v, 0.0), task);
  EXPECT_EQ(last, 1.0);
  Task cancelled;
  cancelled.cancel();
  EXPECT_THROW(isosurface(v, worldOptions(v, 0.0), cancelled), Cancelled);
}

TEST(MeshSmoothing, TaubinSmoothsWithoutShrinking) {
  const double r = 10.0;
  const Volume v = sphereVolume({26, 26, 26}, {1.0, 1.0, 1.0}, {13.0, 12.8, 13.1}, r);
  TriangleMesh mesh = isosurface(v, worldOptions(v, 0.0));
  const double before = meshVolume(mesh);
  SmoothOptions o;
  o.iterations = 20;
  smoothMesh(mesh, o);
  EXPECT_TRUE(meshIsClosed(mesh));
  EXPECT_NEAR(meshVolume(mesh), before, 0.01 * before);
  // Plain Laplacian smoothing (no μ step) shrinks it far more.
  TriangleMesh plain = isosurface(v, worldOptions(v, 0.0));
  o.mu = 0.0;
  smoothMesh(plain, o);
  EXPECT_LT(meshVolume(plain), 0.97 * before);
  Task cancelled;
  cancelled.cancel();
  EXPECT_THROW(smoothMesh(mesh, {}, cancelled), Cancelled);
}

TEST(MeshDecimation, KeepsTheSurfaceWatertightAndItsVolume) {
  const double r = 12.0;
  const Volume v = sphereVolume({30, 30, 30}, {1.0, 1.0, 1.0}, {15.0, 15.2, 14.9}, r);
  TriangleMesh mesh = isosurface(v, worldOptions(v, 0.0));
  const std::size_t before = mesh.triangles.size();
  const double volume = meshVolume(mesh);
  double last = 0.0;
  Task task([&](double f) { last = f; });
  decimateMesh(mesh, {0.1}, task);
  EXPECT_EQ(last, 1.0);
  EXPECT_LE(mesh.triangles.size(), before / 10 + 2);
  EXPECT_GE(mesh.triangles.size(), before / 10 - 2);
  EXPECT_TRUE(meshIsClosed(mesh));
  EXPECT_EQ(eulerCharacteristic(mesh), 2);
  EXPECT_NEAR(meshVolume(mesh), volume, 0.01 * volume);
  EXPECT_EQ(mesh.normals.size(), mesh.positions.size());
  EXPECT_THROW(decimateMesh(mesh, {0.0}), Error);
}

TEST(MeshDecimation, ABlockyLabelSurfaceStaysManifoldAtAnyFraction) {
  // Noise labels: many small, touching pieces and flat faces.
  std::mt19937 rng(3);
  Volume v = Volume::allocate(VoxelType::UInt8, {16, 16, 12});
  for (auto& x : v.voxels<std::uint8_t>())
    x = static_cast<std::uint8_t>(rng() % 3 == 0);
  IsosurfaceOptions o = worldOptions(v, 0.0);
  o.label = 1.0;
  const TriangleMesh source = isosurface(v, o);
  const long euler = eulerCharacteristic(source);
  for (double keep : {0.5, 0.2, 0.01}) {
    TriangleMesh mesh = source;
    decimateMesh(mesh, {keep});
    EXPECT_TRUE(meshIsClosed(mesh)) << keep;
    EXPECT_EQ(eulerCharacteristic(mesh), euler) << keep;
  }
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

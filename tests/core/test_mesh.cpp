// Triangle meshes of the model: the generated shapes are closed, outward-facing and exactly
// `size` across; normals, bounds, the closed test and checkMesh on small meshes whose answers
// are known by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include <glm/geometric.hpp>

#include "core/Error.h"
#include "core/Mesh.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

using test::signedVolume;

// The unit cube [0,1]³ as 8 shared corners and 12 outward triangles.
TriangleMesh weldedCube() {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.positions.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  m.triangles = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                 {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  return m;
}

class MeshShape : public ::testing::TestWithParam<std::pair<ShapeKind, const char*>> {};

TEST_P(MeshShape, IsClosedAndSizeAcrossWithOutwardUnitNormals) {
  const ShapeKind kind = GetParam().first;
  for (const glm::vec3 size :
       {glm::vec3(2.0f, 4.0f, 6.0f), glm::vec3(10.0f), glm::vec3(0.5f, 3.0f, 1.0f)}) {
    const TriangleMesh m = makeShape(kind, size);
    SCOPED_TRACE(std::string(GetParam().second) + " " + std::to_string(size.x) + "," +
                 std::to_string(size.y) + "," + std::to_string(size.z));
    EXPECT_NO_THROW(checkMesh(m, "shape"));
    EXPECT_TRUE(meshIsClosed(m));
    const MeshBounds b = meshBounds(m);
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(b.min[a], -0.5f * size[a], 1e-5f * size[a]) << "axis " << a;
      EXPECT_NEAR(b.max[a], 0.5f * size[a], 1e-5f * size[a]) << "axis " << a;
    }
    EXPECT_NEAR(glm::length(b.centre()), 0.0f, 1e-5f);
    ASSERT_EQ(m.normals.size(), m.positions.size());
    for (std::size_t i = 0; i < m.normals.size(); ++i) {
      ASSERT_NEAR(glm::length(m.normals[i]), 1.0f, 1e-5f) << "vertex " << i;
      // Convex and centred on the origin: every outward normal points away from it.
      ASSERT_GT(glm::dot(m.normals[i], m.positions[i]), 0.0f) << "vertex " << i;
    }
    // Counter-clockwise seen from outside: each face's own normal points away too.
    for (const auto& t : m.triangles) {
      const glm::vec3 &p0 = m.positions[t[0]], &p1 = m.positions[t[1]], &p2 = m.positions[t[2]];
      ASSERT_GT(glm::dot(glm::cross(p1 - p0, p2 - p0), p0 + p1 + p2), 0.0f);
    }
    EXPECT_GT(signedVolume(m), 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Kinds, MeshShape,
                         ::testing::Values(std::make_pair(ShapeKind::Box, "box"),
                                           std::make_pair(ShapeKind::Ellipsoid, "ellipsoid"),
                                           std::make_pair(ShapeKind::Cylinder, "cylinder")));

TEST(MeshShapeVolume, MatchesTheFormulas) {
  const glm::vec3 size(2.0f, 4.0f, 6.0f);
  const double pi = 3.14159265358979323846;
  EXPECT_NEAR(signedVolume(makeShape(ShapeKind::Box, size)), 48.0, 1e-4);
  // The tessellations are inscribed: a little less than the smooth solids (48 rings, 96
  // segments: within 0.3 %).
  const double ellipsoid = 4.0 / 3.0 * pi * 1.0 * 2.0 * 3.0;
  const double cylinder = pi * 1.0 * 2.0 * 6.0;
  EXPECT_NEAR(signedVolume(makeShape(ShapeKind::Ellipsoid, size)), ellipsoid, 3e-3 * ellipsoid);
  EXPECT_LT(signedVolume(makeShape(ShapeKind::Ellipsoid, size)), ellipsoid);
  EXPECT_NEAR(signedVolume(makeShape(ShapeKind::Cylinder, size)), cylinder, 3e-3 * cylinder);
  EXPECT_LT(signedVolume(makeShape(ShapeKind::Cylinder, size)), cylinder);
}

TEST(MeshShapeNames, ListTheKindsInOrder) {
  ASSERT_EQ(shapeNames().size(), 3u);
  EXPECT_EQ(shapeNames()[0], "box");
  EXPECT_EQ(shapeNames()[1], "ellipsoid");
  EXPECT_EQ(shapeNames()[2], "cylinder");
}

TEST(MeshNormals, FlatBoxFacesGetTheirFaceNormals) {
  TriangleMesh m = makeShape(ShapeKind::Box, glm::vec3(3.0f, 1.0f, 2.0f));
  const std::vector<glm::vec3> expected = m.normals;
  m.normals.clear();
  computeNormals(m);
  ASSERT_EQ(m.normals.size(), m.positions.size());
  for (std::size_t i = 0; i < m.normals.size(); ++i) {
    EXPECT_NEAR(glm::length(m.normals[i]), 1.0f, 1e-6f) << "vertex " << i;
    EXPECT_NEAR(glm::distance(m.normals[i], expected[i]), 0.0f, 1e-6f) << "vertex " << i;
  }
}

TEST(MeshNormals, SharedCubeCornersPointOutwardWithUnitLength) {
  TriangleMesh m = weldedCube();
  computeNormals(m);
  ASSERT_EQ(m.normals.size(), 8u);
  const glm::vec3 centre(0.5f);
  for (std::size_t i = 0; i < 8; ++i) {
    EXPECT_NEAR(glm::length(m.normals[i]), 1.0f, 1e-6f) << "corner " << i;
    // Each corner's normal lies in its octant: every component away from the centre.
    const glm::vec3 out = m.positions[i] - centre;
    for (int a = 0; a < 3; ++a)
      EXPECT_GT(m.normals[i][a] * out[a], 0.0f) << "corner " << i << " axis " << a;
  }
  EXPECT_TRUE(meshIsClosed(m));
  EXPECT_NEAR(signedVolume(m), 1.0, 1e-6);
}

TEST(MeshNormals, AVertexOfNoTriangleGetsZero) {
  TriangleMesh m = weldedCube();
  m.positions.emplace_back(5.0f, 5.0f, 5.0f);
  computeNormals(m);
  ASSERT_EQ(m.normals.size(), 9u);
  EXPECT_EQ(m.normals[8], glm::vec3(0.0f));
}

TEST(MeshClosed, AHoleOrAFlippedTriangleOpensIt) {
  TriangleMesh holed = weldedCube();
  holed.triangles.pop_back();
  EXPECT_FALSE(meshIsClosed(holed));
  TriangleMesh flipped = weldedCube();
  std::swap(flipped.triangles[3][1], flipped.triangles[3][2]);
  EXPECT_FALSE(meshIsClosed(flipped));
  EXPECT_FALSE(meshIsClosed(TriangleMesh{}));
  // Degenerate triangles are ignored.
  TriangleMesh degenerate = weldedCube();
  degenerate.triangles.push_back({0, 0, 1});
  EXPECT_TRUE(meshIsClosed(degenerate));
}

TEST(MeshClosed, CornersAtEqualPositionsAreWelded) {
  // The box of makeShape has separate corners per face; a single cube face is open.
  TriangleMesh face;
  face.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  face.triangles = {{0, 1, 2}, {0, 2, 3}};
  EXPECT_FALSE(meshIsClosed(face));
  EXPECT_TRUE(meshIsClosed(makeShape(ShapeKind::Box, glm::vec3(1.0f))));
}

TEST(MeshBoundsOf, EmptyAndKnownMeshes) {
  const MeshBounds empty = meshBounds(TriangleMesh{});
  EXPECT_EQ(empty.min, glm::vec3(0.0f));
  EXPECT_EQ(empty.max, glm::vec3(0.0f));
  TriangleMesh m = weldedCube();
  for (glm::vec3& p : m.positions)
    p = p * glm::vec3(2.0f, 3.0f, 4.0f) - glm::vec3(1.0f);
  const MeshBounds b = meshBounds(m);
  EXPECT_EQ(b.min, glm::vec3(-1.0f));
  EXPECT_EQ(b.max, glm::vec3(1.0f, 2.0f, 3.0f));
  EXPECT_EQ(b.centre(), glm::vec3(0.0f, 0.5f, 1.0f));
}

ErrorCode checkCode(const TriangleMesh& m, std::string* what = nullptr) {
  try {
    checkMesh(m, "cell.obj");
  } catch (const Error& e) {
    if (what)
      *what = e.what();
    return e.code();
  }
  ADD_FAILURE() << "checkMesh accepted the mesh";
  return ErrorCode::InvalidArgument;
}

TEST(MeshCheck, RejectsWhatCannotBeDrawnNamingTheSource) {
  std::string what;
  EXPECT_EQ(checkCode(TriangleMesh{}, &what), ErrorCode::Inconsistent);
  EXPECT_NE(what.find("cell.obj"), std::string::npos) << what;

  TriangleMesh nan = weldedCube();
  nan.positions[5].y = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(checkCode(nan, &what), ErrorCode::Corrupt);
  EXPECT_NE(what.find("vertex 5"), std::string::npos) << what;

  TriangleMesh infinite = weldedCube();
  infinite.positions[0].z = std::numeric_limits<float>::infinity();
  EXPECT_EQ(checkCode(infinite), ErrorCode::Corrupt);

  TriangleMesh outOfRange = weldedCube();
  outOfRange.triangles[7][2] = 8;
  EXPECT_EQ(checkCode(outOfRange, &what), ErrorCode::Corrupt);
  EXPECT_NE(what.find("triangle 7"), std::string::npos) << what;

  TriangleMesh normals = weldedCube();
  computeNormals(normals);
  normals.normals.pop_back();
  EXPECT_EQ(checkCode(normals), ErrorCode::Inconsistent);

  TriangleMesh good = weldedCube();
  EXPECT_NO_THROW(checkMesh(good, "cell.obj"));  // normals are optional
  computeNormals(good);
  EXPECT_NO_THROW(checkMesh(good, "cell.obj"));
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

// Mesh files written by writeMeshFile read back by readMeshFile with the same
// triangles at the same positions, in each format; bad names and meshes give
// errors naming the file, and a failed write leaves no file behind.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <tuple>

#include "core/Error.h"
#include "core/WorldFrame.h"
#include "io/MeshReader.h"
#include "io/MeshWriter.h"
#include "process/Isosurface.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

namespace fs = std::filesystem;

// A closed isosurface with coordinates that need every digit of a float.
TriangleMesh sphere() {
  const Extent e{18, 17, 16};
  const glm::dvec3 spacing(0.512, 0.512, 0.4994);
  Volume v = Volume::allocate(VoxelType::Float32, e);
  for (std::size_t z = 0; z < e.z; ++z)
    for (std::size_t y = 0; y < e.y; ++y)
      for (std::size_t x = 0; x < e.x; ++x) {
        const glm::dvec3 p = glm::dvec3(x, y, z) * spacing - glm::dvec3(4.3, 4.1, 3.9);
        v.voxels<float>()[v.index(x, y, z)] = static_cast<float>(3.1 - glm::length(p));
      }
  IsosurfaceOptions o;
  o.voxelToWorld = voxelToWorld(e, spacing, {{100.25, -3.5, 7.0}, {}});
  return isosurface(v, o);
}

using Corner = std::tuple<float, float, float>;

// Each triangle as its corners' positions, rotated to start at the least, counted.
std::map<std::array<Corner, 3>, int> trianglesByPosition(const TriangleMesh& m) {
  std::map<std::array<Corner, 3>, int> out;
  for (const auto& t : m.triangles) {
    std::array<Corner, 3> c;
    for (std::size_t k = 0; k < 3; ++k) {
      const glm::vec3& p = m.positions[t[k]];
      c[k] = {p.x, p.y, p.z};
    }
    std::rotate(c.begin(), std::min_element(c.begin(), c.end()), c.end());
    ++out[c];
  }
  return out;
}

class MeshWriterFormats : public ::testing::TestWithParam<std::string> {};

TEST_P(MeshWriterFormats, RoundTripsThroughTheReader) {
  const TriangleMesh mesh = sphere();
  ASSERT_TRUE(meshIsClosed(mesh));
  const fs::path file = test::scratchDir("mesh_writer_" + GetParam()) / ("surface." + GetParam());
  writeMeshFile(mesh, file);
  const MeshFile read = readMeshFile(file);
  EXPECT_EQ(read.format, GetParam());
  ASSERT_EQ(read.parts.size(), 1u);
  const TriangleMesh& back = read.parts[0].mesh;
  EXPECT_EQ(back.triangles.size(), mesh.triangles.size());
  // STL repeats each corner with its face's normal: the reader welds equal
  // positions of equal normals only, so its vertex count is its own.
  if (GetParam() != "stl") {
    EXPECT_EQ(back.positions.size(), mesh.positions.size());
  }
  // The same triangles, corner for corner, in the same orientation.
  EXPECT_EQ(trianglesByPosition(back), trianglesByPosition(mesh));
  EXPECT_TRUE(meshIsClosed(back));
  EXPECT_NEAR(test::signedVolume(back), test::signedVolume(mesh), 1e-6 * test::signedVolume(mesh));
  if (GetParam() != "stl") {
    // Vertex normals kept: the reader's normal at each position is the writer's.
    std::map<Corner, glm::vec3> normals;
    for (std::size_t i = 0; i < mesh.positions.size(); ++i)
      normals[{mesh.positions[i].x, mesh.positions[i].y, mesh.positions[i].z}] = mesh.normals[i];
    for (std::size_t i = 0; i < back.positions.size(); ++i) {
      const glm::vec3& p = back.positions[i];
      EXPECT_LT(glm::length(back.normals[i] - normals.at({p.x, p.y, p.z})), 1e-5f);
    }
  }
  for (const auto& entry : fs::directory_iterator(file.parent_path()))
    EXPECT_EQ(entry.path().filename(), file.filename()) << "a file beside the mesh";
}

INSTANTIATE_TEST_SUITE_P(Formats, MeshWriterFormats, ::testing::Values("obj", "ply", "stl"));

TEST(MeshWriter, TheExtensionPicksTheFormatInAnyCase) {
  EXPECT_EQ(meshFormatFor("a/b.OBJ"), "obj");
  EXPECT_EQ(meshFormatFor("b.Ply"), "ply");
  EXPECT_EQ(meshFormatFor("b.stl"), "stl");
  EXPECT_EQ(meshFormatFor("b.gltf"), "");
  EXPECT_EQ(meshFormatFor("b"), "");
}

TEST(MeshWriter, BadNamesAndMeshesNameTheFile) {
  const fs::path dir = test::scratchDir("mesh_writer_errors");
  auto expectError = [](const TriangleMesh& m, const fs::path& file, ErrorCode code) {
    try {
      writeMeshFile(m, file);
      ADD_FAILURE() << file << " was written";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), code) << e.what();
      EXPECT_NE(std::string(e.what()).find(file.filename().string()), std::string::npos);
    }
    EXPECT_FALSE(fs::exists(file));
  };
  const TriangleMesh good = makeShape(ShapeKind::Box, glm::vec3(1.0f));
  expectError(good, dir / "surface.vtk", ErrorCode::InvalidArgument);
  expectError(TriangleMesh{}, dir / "empty.obj", ErrorCode::InvalidArgument);
  TriangleMesh broken = good;
  broken.triangles[0][1] = 1000;
  expectError(broken, dir / "broken.ply", ErrorCode::InvalidArgument);
  expectError(good, dir / "no_such_folder" / "surface.stl", ErrorCode::WriteFailed);
  EXPECT_TRUE(fs::is_empty(dir));
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

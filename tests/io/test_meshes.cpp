// Mesh files: the real ones of ../shared/data/meshes load with the counts, bounds and
// materials their README gives; broken, lying and huge ones give a typed error naming the
// file, never a crash and never an allocation of what a header claims.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "core/Error.h"
#include "core/Mesh.h"
#include "io/Libraries.h"
#include "io/MeshReader.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

namespace fs = std::filesystem;

fs::path meshes() {
  return test::sharedData() / "meshes";
}

void writeFile(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(out.good()) << path;
}

std::string readFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

template <typename T>
std::string bytesOf(const T& value) {
  std::string out(sizeof(T), '\0');
  std::memcpy(out.data(), &value, sizeof(T));
  return out;
}

using test::signedVolume;

double area(const TriangleMesh& m) {
  double s = 0.0;
  for (const auto& t : m.triangles) {
    const glm::dvec3 a(m.positions[t[0]]), b(m.positions[t[1]]), c(m.positions[t[2]]);
    s += 0.5 * glm::length(glm::cross(b - a, c - a));
  }
  return s;
}

// Unit normals; zero is allowed only at a vertex whose faces cancel out (zero area, or the
// same triangle twice with opposite windings, as fly_DA1_neuron.ply has 280 times).
void expectUnitNormals(const TriangleMesh& m) {
  ASSERT_EQ(m.normals.size(), m.positions.size());
  std::vector<glm::dvec3> sum(m.positions.size(), glm::dvec3(0.0));
  std::vector<double> total(m.positions.size(), 0.0);
  for (const auto& t : m.triangles) {
    const glm::dvec3 a(m.positions[t[0]]), b(m.positions[t[1]]), c(m.positions[t[2]]);
    const glm::dvec3 n = glm::cross(b - a, c - a);
    for (std::uint32_t i : t) {
      sum[i] += n;
      total[i] += glm::length(n);
    }
  }
  std::size_t bad = 0;
  for (std::size_t i = 0; i < m.normals.size(); ++i) {
    const float length = glm::length(m.normals[i]);
    const bool cancels = glm::length(sum[i]) <= 1e-6 * total[i];
    if (std::abs(length - 1.0f) > 1e-4f && !(cancels && length == 0.0f))
      ++bad;
  }
  EXPECT_EQ(bad, 0u) << "normals that are not of unit length";
}

// Reads `file` expecting Error(code) whose message names the file and says each of `mentions`.
void expectError(const fs::path& file, ErrorCode code,
                 const std::vector<std::string>& mentions = {},
                 const MeshReadOptions& options = {}) {
  SCOPED_TRACE(file.filename().string());
  try {
    readMeshFile(file, options);
    ADD_FAILURE() << file << " was read without an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), code) << e.what();
    const std::string what = e.what();
    EXPECT_NE(what.find(file.filename().string()), std::string::npos) << what;
    EXPECT_FALSE(e.reason().empty());
    for (const std::string& m : mentions)
      EXPECT_NE(what.find(m), std::string::npos) << "\"" << m << "\" not in: " << what;
  }
}

// -------------------------------------------------------------------------------------------
// The real files

struct SharedMesh {
  const char* file;
  const char* format;
  std::size_t vertices, triangles;
};

class MeshFiles : public ::testing::TestWithParam<SharedMesh> {};

TEST_P(MeshFiles, LoadWithTheCountsOfTheReadme) {
  const SharedMesh& expected = GetParam();
  const fs::path file = meshes() / expected.file;
  EXPECT_TRUE(looksLikeMesh(file));
  const MeshFile f = readMeshFile(file);
  EXPECT_EQ(f.format, expected.format);
  ASSERT_EQ(f.parts.size(), 1u);
  const MeshPart& part = f.parts[0];
  EXPECT_EQ(part.name, file.stem().string());
  EXPECT_FALSE(part.color.has_value());
  EXPECT_TRUE(f.notes.empty());
  EXPECT_EQ(part.mesh.triangles.size(), expected.triangles);
  // assimp welds equal vertices (JoinIdenticalVertices) and splits a position whose corners
  // have different normals; these files have neither duplicates nor split normals (the VTK
  // OBJ has one normal per position), so the README's counts hold exactly.
  EXPECT_EQ(part.mesh.positions.size(), expected.vertices);
  expectUnitNormals(part.mesh);
  EXPECT_NO_THROW(checkMesh(part.mesh, expected.file));
}

INSTANTIATE_TEST_SUITE_P(
    SharedData, MeshFiles,
    ::testing::Values(SharedMesh{"zebrafish_brain_outline.obj", "obj", 19946, 40000},
                      SharedMesh{"fly_neuropil.obj", "obj", 8997, 18000},
                      SharedMesh{"fly_lateral_horn.obj", "obj", 380, 756},
                      SharedMesh{"fly_DA1_neuron.ply", "ply", 17875, 36127},
                      SharedMesh{"nucleus_surface_vtk.obj", "obj", 4430, 8856}),
    [](const auto& param) {
      std::string name = fs::path(param.param.file).stem().string();
      std::replace(name.begin(), name.end(), '-', '_');
      return name;
    });

TEST(MeshFilesNucleus, IsWatertightInTheVolumeFrame) {
  const MeshFile f = readMeshFile(meshes() / "nucleus_surface_vtk.obj");
  ASSERT_EQ(f.parts.size(), 1u);
  const TriangleMesh& m = f.parts[0].mesh;
  EXPECT_TRUE(meshIsClosed(m));
  // README: bounds x 17.63–41.84, y 25.29–43.56, z 7.56–13.76 µm (coordinates untouched).
  const MeshBounds b = meshBounds(m);
  EXPECT_NEAR(b.min.x, 17.63, 0.01);
  EXPECT_NEAR(b.max.x, 41.84, 0.01);
  EXPECT_NEAR(b.min.y, 25.29, 0.01);
  EXPECT_NEAR(b.max.y, 43.56, 0.01);
  EXPECT_NEAR(b.min.z, 7.56, 0.01);
  EXPECT_NEAR(b.max.z, 13.76, 0.01);
  // README: enclosed volume 1,625.5 µm³, area 869.6 µm² (given to 0.1).
  EXPECT_NEAR(std::abs(signedVolume(m)), 1625.5, 0.1);
  EXPECT_NEAR(area(m), 869.6, 0.1);
}

TEST(MeshFilesOthers, AreNotMeshes) {
  EXPECT_FALSE(looksLikeMesh(meshes() / "LICENSE.nat.txt"));
  EXPECT_FALSE(looksLikeMesh(test::sharedData() / "imagej/spots_2ch.tif"));
  EXPECT_FALSE(looksLikeMesh(meshes() / "no_such_mesh.obj"));
  EXPECT_FALSE(looksLikeMesh(meshes()));
  expectError(meshes() / "LICENSE.nat.txt", ErrorCode::UnknownFormat);
  expectError(test::sharedData() / "imagej/spots_2ch.tif", ErrorCode::UnknownFormat);
  expectError(meshes() / "no_such_mesh.obj", ErrorCode::NotFound);
  expectError(meshes(), ErrorCode::UnknownFormat);
}

TEST(MeshLibraries, ListAssimp) {
  const auto libs = ioLibraries();
  const auto it =
      std::find_if(libs.begin(), libs.end(), [](const auto& l) { return l.name == "assimp"; });
  ASSERT_NE(it, libs.end());
  EXPECT_EQ(it->licence, "BSD-3-Clause");
  EXPECT_EQ(it->version.rfind("5.", 0), 0u) << it->version;  // Debian 12 ships 5.2
}

// -------------------------------------------------------------------------------------------
// Amira HyperSurface

const std::vector<glm::vec3> kTetraPositions = {{-1, -1, -1}, {1, 1, -1}, {1, -1, 1}, {-1, 1, 1}};
const std::vector<std::array<std::uint32_t, 3>> kTetraTriangles = {
    {0, 1, 2}, {2, 1, 3}, {3, 1, 0}, {0, 2, 3}};

TEST(SurfFiles, TetrahedronAsciiAndBinaryAgree) {
  const MeshFile ascii = readMeshFile(meshes() / "tetrahedron.surf");
  const MeshFile binary = readMeshFile(meshes() / "tetrahedron-bin.surf");
  for (const MeshFile* f : {&ascii, &binary}) {
    EXPECT_EQ(f->format, "amira-surf");
    EXPECT_TRUE(f->notes.empty());
    ASSERT_EQ(f->parts.size(), 1u);
    const MeshPart& p = f->parts[0];
    EXPECT_EQ(p.name, "Inside");
    ASSERT_TRUE(p.color.has_value());
    EXPECT_EQ(*p.color, glm::vec3(1.0f, 0.0f, 0.0f));
    EXPECT_EQ(p.mesh.positions, kTetraPositions);
    EXPECT_EQ(p.mesh.triangles, kTetraTriangles);  // the file's 1-based indices, minus one
    EXPECT_TRUE(meshIsClosed(p.mesh));
    EXPECT_NEAR(signedVolume(p.mesh), 8.0 / 3.0, 1e-6);  // outward-facing
    expectUnitNormals(p.mesh);
    // A regular tetrahedron centred on the origin: each corner's normal points at it.
    for (std::size_t i = 0; i < 4; ++i) {
      EXPECT_NEAR(glm::distance(p.mesh.normals[i], glm::normalize(p.mesh.positions[i])), 0.0f,
                  1e-5f);
    }
  }
  EXPECT_EQ(ascii.parts[0].mesh.normals, binary.parts[0].mesh.normals);
}

TEST(SurfFiles, WithoutMaterialColourHasNone) {
  const MeshFile f = readMeshFile(meshes() / "tetrahedron_nocol.surf");
  ASSERT_EQ(f.parts.size(), 1u);
  EXPECT_EQ(f.parts[0].name, "Inside");
  EXPECT_FALSE(f.parts[0].color.has_value());
  EXPECT_EQ(f.parts[0].mesh.positions, kTetraPositions);
  EXPECT_EQ(f.parts[0].mesh.triangles, kTetraTriangles);
}

TEST(SurfFiles, MalformedOnesGiveTheirProblem) {
  // "Triangles 1000000" and then the patch's '}': nothing listed.
  expectError(meshes() / "tetrahedron_badtrianglenum.surf", ErrorCode::Inconsistent,
              {"line 34", "patch 1", "1000000 triangles", "lists 0"});
  // Its only patch has no Triangles section: skipped, and then nothing is left.
  expectError(meshes() / "tetrahedron_notriangles.surf", ErrorCode::Inconsistent,
              {"patch 1 (Inside) has no triangles"});
  // Material DL1 (line 112) has no '{', which unbalances the rest of the Materials list.
  expectError(meshes() / "malformed_labels.surf", ErrorCode::Corrupt,
              {"line 112", "Materials", "\"DL1\""});
}

const char* kTetraHeader =
    "# HyperSurface 0.1 ASCII\n"
    "\n"
    "Parameters {\n"
    "    Materials {\n"
    "        Exterior {\n"
    "            Id 1\n"
    "        }\n"
    "        Inside {\n"
    "            Color 0.2 0.4 1,\n"
    "            Id 2\n"
    "        }\n"
    "    }\n"
    "    Units { Coordinates \"um\" }\n"
    "}\n"
    "\n"
    "Vertices 4\n"
    "    -1 -1 -1\n"
    "    1 1 -1\n"
    "    1 -1 1\n"
    "    -1 1 1\n"
    "NBranchingPoints 0\n"
    "NVerticesOnCurves 0\n"
    "BoundaryCurves 0\n";

TEST(SurfFiles, ExteriorInsidePatchesBelongToTheOuterRegionTurnedAround) {
  const fs::path dir = test::scratchDir("surf-outer");
  writeFile(dir / "outer.surf", std::string(kTetraHeader) +
                                    "Patches 1\n"
                                    "{\n"
                                    "InnerRegion Exterior\n"
                                    "OuterRegion Inside\n"
                                    "BoundaryID 0\n"
                                    "BranchingPoints 0\n"
                                    "Triangles 4\n"
                                    "  1 3 2\n  3 4 2\n  4 1 2\n  1 4 3\n"
                                    "}\n");
  const MeshFile f = readMeshFile(dir / "outer.surf");
  ASSERT_EQ(f.parts.size(), 1u);
  EXPECT_EQ(f.parts[0].name, "Inside");
  ASSERT_TRUE(f.parts[0].color.has_value());
  EXPECT_NEAR(glm::distance(*f.parts[0].color, glm::vec3(0.2f, 0.4f, 1.0f)), 0.0f, 1e-6f);
  EXPECT_EQ(f.parts[0].mesh.triangles, kTetraTriangles);
  EXPECT_GT(signedVolume(f.parts[0].mesh), 0.0);
}

TEST(SurfFiles, OnePartPerMaterialWithOnlyItsVertices) {
  const fs::path dir = test::scratchDir("surf-materials");
  writeFile(dir / "two.surf",
            "# HyperSurface 0.1 ASCII\n"
            "Parameters {\n"
            "  Materials {\n"
            "    Exterior { Id 0 }\n"
            "    Left { Id 1, Color 0 0.5 1 }\n"
            "    Right { Id 2 }\n"
            "  }\n"
            "}\n"
            "Vertices 7\n"
            "0 0 0\n1 0 0\n0 1 0\n5 5 5\n6 5 5\n5 6 5\n9 9 9\n"
            "NBranchingPoints 0\nNVerticesOnCurves 0\nBoundaryCurves 0\n"
            "Patches 4\n"
            "{\nInnerRegion Right\nOuterRegion Exterior\nBoundaryID 0\nBranchingPoints 0\n"
            "Triangles 1\n4 5 6\n}\n"
            "{ InnerRegion Left\tOuterRegion Right\nBoundaryID 0\nBranchingPoints 0\n}\n"
            "{\nInnerRegion Left\nOuterRegion Exterior\nTriangles 2\n1 2 3\n3 2 4\n}\n"
            "{\nInnerRegion Right\nOuterRegion Left\nTriangles 1\n4 6 2\n}\n");
  const MeshFile f = readMeshFile(dir / "two.surf");
  ASSERT_EQ(f.parts.size(), 2u);
  // In the order the patches name them.
  const MeshPart& right = f.parts[0];
  const MeshPart& left = f.parts[1];
  EXPECT_EQ(right.name, "Right");
  EXPECT_FALSE(right.color.has_value());
  EXPECT_EQ(right.mesh.positions,
            (std::vector<glm::vec3>{{1, 0, 0}, {5, 5, 5}, {6, 5, 5}, {5, 6, 5}}));
  EXPECT_EQ(right.mesh.triangles,
            (std::vector<std::array<std::uint32_t, 3>>{{1, 2, 3}, {1, 3, 0}}));
  EXPECT_EQ(left.name, "Left");
  ASSERT_TRUE(left.color.has_value());
  EXPECT_EQ(*left.color, glm::vec3(0.0f, 0.5f, 1.0f));
  EXPECT_EQ(left.mesh.positions,
            (std::vector<glm::vec3>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 5, 5}}));
  EXPECT_EQ(left.mesh.triangles, (std::vector<std::array<std::uint32_t, 3>>{{0, 1, 2}, {2, 1, 3}}));
  // Vertex 7 is used by no patch, and patch 2 has no triangles.
  ASSERT_EQ(f.notes.size(), 1u);
  EXPECT_NE(f.notes[0].find("patch 2 (Left) has no triangles"), std::string::npos) << f.notes[0];
  EXPECT_NE(f.notes[0].find("skipped"), std::string::npos) << f.notes[0];
}

TEST(SurfFiles, BrokenOnesNameTheFileAndTheProblem) {
  const fs::path dir = test::scratchDir("surf-bad");
  const std::string ascii = readFile(meshes() / "tetrahedron.surf");
  const std::string binary = readFile(meshes() / "tetrahedron-bin.surf");
  ASSERT_EQ(binary.size(), 593u);

  writeFile(dir / "cut_in_triangles-bin.surf", binary.substr(0, 560));
  expectError(dir / "cut_in_triangles-bin.surf", ErrorCode::Truncated, {"triangles of patch 1"});
  writeFile(dir / "cut_in_vertices-bin.surf", binary.substr(0, 0x160));
  expectError(dir / "cut_in_vertices-bin.surf", ErrorCode::Truncated, {"4 vertices"});
  const std::size_t cut = ascii.find("  3 2 4\n") + 8;
  writeFile(dir / "cut_in_triangles.surf", ascii.substr(0, cut));
  expectError(dir / "cut_in_triangles.surf", ErrorCode::Truncated, {"after 2 of the 4 triangles"});
  writeFile(dir / "cut_in_parameters.surf", ascii.substr(0, 80));
  expectError(dir / "cut_in_parameters.surf", ErrorCode::Truncated);

  std::string outOfRange = ascii;
  outOfRange.replace(outOfRange.find("  4 2 1"), 7, "  4 2 9");
  writeFile(dir / "out_of_range.surf", outOfRange);
  expectError(dir / "out_of_range.surf", ErrorCode::Corrupt,
              {"triangle 3 uses vertex 9", "4 vertices"});
  std::string zero = ascii;
  zero.replace(zero.find("  1 3 4"), 7, "  0 3 4");
  writeFile(dir / "zero_index.surf", zero);
  expectError(dir / "zero_index.surf", ErrorCode::Corrupt, {"uses vertex 0"});

  std::string more = ascii;
  more.replace(more.find("Triangles 4"), 11, "Triangles 3");
  writeFile(dir / "more_triangles.surf", more);
  expectError(dir / "more_triangles.surf", ErrorCode::Inconsistent, {"more triangles than the 3"});

  std::string fewerVertices = ascii;
  fewerVertices.replace(fewerVertices.find("Vertices 4"), 10, "Vertices 5");
  writeFile(dir / "vertex_count.surf", fewerVertices);
  expectError(dir / "vertex_count.surf", ErrorCode::Inconsistent, {"Vertices 5"});

  std::string huge = ascii;
  huge.replace(huge.find("Vertices 4"), 10, "Vertices 1000000000000");
  writeFile(dir / "huge.surf", huge);
  expectError(dir / "huge.surf", ErrorCode::TooLarge, {"1000000000000 vertices"});
  std::string hugeBinary = binary;
  hugeBinary.replace(hugeBinary.find("Vertices 4"), 10, "Vertices 1000000000000");
  writeFile(dir / "huge-bin.surf", hugeBinary);
  expectError(dir / "huge-bin.surf", ErrorCode::TooLarge, {"1000000000000 vertices"});
  std::string hugeTriangles = binary;
  hugeTriangles.replace(hugeTriangles.find("Triangles 4"), 11, "Triangles 4000000000");
  writeFile(dir / "huge_triangles-bin.surf", hugeTriangles);
  MeshReadOptions small;
  small.memoryLimit = 1 << 20;
  expectError(dir / "huge_triangles-bin.surf", ErrorCode::TooLarge, {"4000000000 triangles"},
              small);

  std::string encoding = ascii;
  encoding.replace(0, 24, "# HyperSurface 0.1 ZIPPED");
  writeFile(dir / "encoding.surf", encoding);
  expectError(dir / "encoding.surf", ErrorCode::Unsupported, {"ZIPPED"});

  std::string extraBrace = ascii;
  extraBrace.replace(extraBrace.find("Vertices 4"), 0, "}\n");
  writeFile(dir / "extra_brace.surf", extraBrace);
  expectError(dir / "extra_brace.surf", ErrorCode::Corrupt, {"line 19"});
}

// -------------------------------------------------------------------------------------------
// Formats through assimp, written here

// The unit cube as PLY: 8 vertices, 12 outward triangles.
const std::vector<std::array<float, 3>> kCubeVertices = {
    {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {1, 1, 1}};
const std::vector<std::array<int, 3>> kCubeFaces = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6},
                                                    {0, 1, 5}, {0, 5, 4}, {2, 6, 7}, {2, 7, 3},
                                                    {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};

std::string plyHeader(const std::string& format, const std::string& vertices,
                      const std::string& faces) {
  return "ply\nformat " + format + " 1.0\ncomment written by test_meshes\nelement vertex " +
         vertices + "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
         faces + "\nproperty list uchar int vertex_indices\nend_header\n";
}

std::string binaryCubePly() {
  std::string out = plyHeader("binary_little_endian", "8", "12");
  for (const auto& v : kCubeVertices)
    for (float c : v)
      out += bytesOf(c);
  for (const auto& f : kCubeFaces) {
    out += '\x03';
    for (int i : f)
      out += bytesOf(i);
  }
  return out;
}

std::string asciiCubePly() {
  std::string out = plyHeader("ascii", "8", "12");
  for (const auto& v : kCubeVertices)
    out += std::to_string(v[0]) + " " + std::to_string(v[1]) + " " + std::to_string(v[2]) + "\n";
  for (const auto& f : kCubeFaces)
    out += "3 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) +
           "\n";
  return out;
}

TEST(MeshFormats, PlyAsciiAndBinaryGiveTheCube) {
  const fs::path dir = test::scratchDir("mesh-ply");
  writeFile(dir / "cube.ply", binaryCubePly());
  writeFile(dir / "cube_ascii.ply", asciiCubePly());
  writeFile(dir / "cube_named.txt", binaryCubePly());  // the content decides, not the name
  for (const char* name : {"cube.ply", "cube_ascii.ply", "cube_named.txt"}) {
    SCOPED_TRACE(name);
    EXPECT_TRUE(looksLikeMesh(dir / name));
    const MeshFile f = readMeshFile(dir / name);
    EXPECT_EQ(f.format, "ply");
    ASSERT_EQ(f.parts.size(), 1u);
    const TriangleMesh& m = f.parts[0].mesh;
    ASSERT_EQ(m.positions.size(), 8u);
    ASSERT_EQ(m.triangles.size(), 12u);
    for (std::size_t i = 0; i < 8; ++i)
      EXPECT_EQ(m.positions[i],
                glm::vec3(kCubeVertices[i][0], kCubeVertices[i][1], kCubeVertices[i][2]));
    for (std::size_t i = 0; i < 12; ++i) {
      for (std::size_t k = 0; k < 3; ++k)
        EXPECT_EQ(m.triangles[i][k], static_cast<std::uint32_t>(kCubeFaces[i][k]));
    }
    EXPECT_TRUE(meshIsClosed(m));
    EXPECT_NEAR(signedVolume(m), 1.0, 1e-6);
    expectUnitNormals(m);  // computed: the file has none
  }
}

std::string tetraStlBinary() {
  std::string out(80, ' ');
  out.replace(0, 5, "solid");  // as some writers do: a binary STL starting "solid"
  out += bytesOf(std::uint32_t{4});
  for (const auto& t : kTetraTriangles) {
    const glm::vec3 &a = kTetraPositions[t[0]], &b = kTetraPositions[t[1]],
                    &c = kTetraPositions[t[2]];
    const glm::vec3 n = glm::normalize(glm::cross(b - a, c - a));
    for (const glm::vec3& v : {n, a, b, c})
      for (int k = 0; k < 3; ++k)
        out += bytesOf(v[k]);
    out += bytesOf(std::uint16_t{0});
  }
  return out;
}

std::string tetraStlAscii() {
  std::string out = "solid tetra\n";
  for (const auto& t : kTetraTriangles) {
    out += "  facet normal 0 0 0\n    outer loop\n";
    for (std::uint32_t i : t) {
      const glm::vec3& p = kTetraPositions[i];
      out += "      vertex " + std::to_string(p.x) + " " + std::to_string(p.y) + " " +
             std::to_string(p.z) + "\n";
    }
    out += "    endloop\n  endfacet\n";
  }
  return out + "endsolid tetra\n";
}

TEST(MeshFormats, StlAsciiAndBinaryGiveTheTetrahedron) {
  const fs::path dir = test::scratchDir("mesh-stl");
  writeFile(dir / "tetra.stl", tetraStlBinary());
  writeFile(dir / "tetra_ascii.stl", tetraStlAscii());
  writeFile(dir / "tetra_binary.dat", tetraStlBinary());
  for (const char* name : {"tetra.stl", "tetra_ascii.stl", "tetra_binary.dat"}) {
    SCOPED_TRACE(name);
    EXPECT_TRUE(looksLikeMesh(dir / name));
    const MeshFile f = readMeshFile(dir / name);
    EXPECT_EQ(f.format, "stl");
    ASSERT_EQ(f.parts.size(), 1u);
    const TriangleMesh& m = f.parts[0].mesh;
    EXPECT_EQ(m.triangles.size(), 4u);
    // STL repeats corners per facet; welding keeps corners apart whose normals differ (the
    // binary file's facet normals) and joins them where the normals agree (all 0 in ASCII).
    EXPECT_TRUE(m.positions.size() == 4u || m.positions.size() == 12u) << m.positions.size();
    EXPECT_TRUE(meshIsClosed(m));
    EXPECT_NEAR(signedVolume(m), 8.0 / 3.0, 1e-5);
    const MeshBounds b = meshBounds(m);
    EXPECT_EQ(b.min, glm::vec3(-1.0f));
    EXPECT_EQ(b.max, glm::vec3(1.0f));
  }
}

TEST(MeshFormats, ObjPolygonsAreTriangulatedAndLinesLeftOut) {
  const fs::path dir = test::scratchDir("mesh-obj");
  writeFile(dir / "quad_line.obj",
            "# a quad and a line\nmtllib missing.mtl\no thing\nv 0 0 0\nv 2 0 0\nv 2 3 0\nv 0 3 0\n"
            "v 7 7 7\nf 1 2 3 4\nl 1 5\n");
  const MeshFile f = readMeshFile(dir / "quad_line.obj");
  EXPECT_EQ(f.format, "obj");
  ASSERT_EQ(f.parts.size(), 1u);
  EXPECT_EQ(f.parts[0].name, "quad_line");
  const TriangleMesh& m = f.parts[0].mesh;
  EXPECT_EQ(m.triangles.size(), 2u);
  EXPECT_EQ(m.positions.size(), 4u);  // the line's end (7,7,7) is not kept
  const MeshBounds b = meshBounds(m);
  EXPECT_EQ(b.min, glm::vec3(0.0f));
  EXPECT_EQ(b.max, glm::vec3(2.0f, 3.0f, 0.0f));
  EXPECT_NEAR(area(m), 6.0, 1e-6);
  for (const glm::vec3& n : m.normals)
    EXPECT_NEAR(glm::distance(n, glm::vec3(0, 0, 1)), 0.0f, 1e-6f);
  ASSERT_EQ(f.notes.size(), 1u);
  EXPECT_NE(f.notes[0].find("1 points and lines"), std::string::npos) << f.notes[0];
}

std::string base64(const std::string& bytes) {
  static const char* digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    std::uint32_t v = static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i])) << 16;
    if (i + 1 < bytes.size())
      v |= static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i + 1])) << 8;
    if (i + 2 < bytes.size())
      v |= static_cast<unsigned char>(bytes[i + 2]);
    out += digits[(v >> 18) & 63];
    out += digits[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? digits[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? digits[v & 63] : '=';
  }
  return out;
}

// One triangle (0,0,0) (1,0,0) (0,1,0) under a node that scales by 2 and moves by (10,20,30).
std::string triangleBuffer() {
  std::string out;
  for (float c : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f})
    out += bytesOf(c);
  for (std::uint16_t i : {std::uint16_t{0}, std::uint16_t{1}, std::uint16_t{2},
                          std::uint16_t{0}})  // the last one pads to 4 bytes
    out += bytesOf(i);
  return out;
}

std::string gltfJson(const std::string& bufferUri) {
  return R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
  "nodes": [{"mesh": 0, "matrix": [2,0,0,0, 0,2,0,0, 0,0,2,0, 10,20,30,1]}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
  "buffers": [{)" +
         (bufferUri.empty() ? std::string() : "\"uri\": \"" + bufferUri + "\", ") +
         R"("byteLength": 44}],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36},
                  {"buffer": 0, "byteOffset": 36, "byteLength": 6}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                 "min": [0,0,0], "max": [1,1,0]},
                {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}]})";
}

std::string glb() {
  std::string json = gltfJson("");
  while (json.size() % 4)
    json += ' ';
  const std::string bin = triangleBuffer();
  std::string out = "glTF" + bytesOf(std::uint32_t{2}) +
                    bytesOf(static_cast<std::uint32_t>(12 + 8 + json.size() + 8 + bin.size()));
  out += bytesOf(static_cast<std::uint32_t>(json.size())) + "JSON" + json;
  out += bytesOf(static_cast<std::uint32_t>(bin.size())) + std::string("BIN\0", 4) + bin;
  return out;
}

TEST(MeshFormats, GltfAndGlbApplyTheNodeTransform) {
  const fs::path dir = test::scratchDir("mesh-gltf");
  writeFile(dir / "embedded.gltf",
            gltfJson("data:application/octet-stream;base64," + base64(triangleBuffer())));
  writeFile(dir / "external.gltf", gltfJson("external.bin"));
  writeFile(dir / "external.bin", triangleBuffer());
  writeFile(dir / "binary.glb", glb());
  for (const char* name : {"embedded.gltf", "external.gltf", "binary.glb"}) {
    SCOPED_TRACE(name);
    EXPECT_TRUE(looksLikeMesh(dir / name));
    const MeshFile f = readMeshFile(dir / name);
    EXPECT_EQ(f.format, "gltf");
    ASSERT_EQ(f.parts.size(), 1u);
    const TriangleMesh& m = f.parts[0].mesh;
    EXPECT_EQ(m.positions, (std::vector<glm::vec3>{{10, 20, 30}, {12, 20, 30}, {10, 22, 30}}));
    EXPECT_EQ(m.triangles, (std::vector<std::array<std::uint32_t, 3>>{{0, 1, 2}}));
    ASSERT_EQ(m.normals.size(), 3u);
    EXPECT_EQ(m.normals[0], glm::vec3(0, 0, 1));  // computed: assimp generates none
  }
  std::string cut = glb();
  cut.resize(cut.size() - 20);
  writeFile(dir / "cut.glb", cut);
  expectError(dir / "cut.glb", ErrorCode::Truncated);
}

// -------------------------------------------------------------------------------------------
// Broken files through assimp

TEST(MeshBadFiles, GiveATypedErrorNamingTheFile) {
  const fs::path dir = test::scratchDir("mesh-bad");
  const std::string cube = binaryCubePly();
  writeFile(dir / "truncated.ply", cube.substr(0, cube.size() - 100));
  expectError(dir / "truncated.ply", ErrorCode::Truncated, {"8 vertices and 12 faces"});
  writeFile(dir / "header_only.ply", plyHeader("binary_little_endian", "8", "12"));
  expectError(dir / "header_only.ply", ErrorCode::Truncated);
  writeFile(dir / "no_end_header.ply", "ply\nformat ascii 1.0\nelement vertex 3\n");
  expectError(dir / "no_end_header.ply", ErrorCode::Truncated, {"end_header"});

  writeFile(dir / "huge.ply",
            plyHeader("binary_little_endian", "1000000000000", "1") + std::string(64, '\0'));
  expectError(dir / "huge.ply", ErrorCode::TooLarge, {"1000000000000 vertices"});
  writeFile(dir / "huge_ascii.ply", plyHeader("ascii", "1000000000000", "1") + "0 0 0\n");
  expectError(dir / "huge_ascii.ply", ErrorCode::TooLarge, {"1000000000000 vertices"});
  writeFile(dir / "absurd.ply", plyHeader("ascii", "3", "18446744073709551615") + "0 0 0\n");
  expectError(dir / "absurd.ply", ErrorCode::TooLarge);
  // Within what a small budget refuses, the claim is refused before the file is found short.
  writeFile(dir / "million.ply", plyHeader("binary_little_endian", "1000000", "0"));
  MeshReadOptions small;
  small.memoryLimit = 10 << 20;
  expectError(dir / "million.ply", ErrorCode::TooLarge, {"1000000 vertices"}, small);
  expectError(dir / "million.ply", ErrorCode::Truncated);
  MeshReadOptions tiny;
  tiny.memoryLimit = 4096;
  expectError(meshes() / "fly_DA1_neuron.ply", ErrorCode::TooLarge, {}, tiny);

  writeFile(dir / "out_of_range.ply",
            plyHeader("ascii", "3", "1") + "0 0 0\n1 0 0\n0 1 0\n3 0 1 9\n");
  expectError(dir / "out_of_range.ply", ErrorCode::Corrupt, {"out of range"});

  writeFile(dir / "nan.obj", "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n");
  expectError(dir / "nan.obj", ErrorCode::Corrupt, {"not a number"});
  writeFile(dir / "infinite.obj", "v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n");
  expectError(dir / "infinite.obj", ErrorCode::Corrupt, {"not a number"});
  writeFile(dir / "face_out_of_range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n");
  expectError(dir / "face_out_of_range.obj", ErrorCode::Corrupt, {"index out of range"});
  writeFile(dir / "empty.obj", "");
  expectError(dir / "empty.obj", ErrorCode::Truncated, {"empty"});
  writeFile(dir / "no_geometry.obj", "# exported without faces\no nothing\n");
  expectError(dir / "no_geometry.obj", ErrorCode::Inconsistent, {"no triangles"});
  writeFile(dir / "points_only.obj", "v 0 0 0\nv 1 0 0\np 1 2\n");
  expectError(dir / "points_only.obj", ErrorCode::Inconsistent, {"no triangles"});
  writeFile(dir / "comments.obj", "# nothing but a comment\n");
  expectError(dir / "comments.obj", ErrorCode::UnknownFormat);

  const std::string stl = tetraStlBinary();
  writeFile(dir / "truncated.stl", stl.substr(0, stl.size() - 30));
  expectError(dir / "truncated.stl", ErrorCode::Truncated, {"4 triangles"});
  std::string hugeStl = stl;
  hugeStl.replace(80, 4, bytesOf(std::uint32_t{4000000000u}));
  writeFile(dir / "huge.stl", hugeStl);
  expectError(dir / "huge.stl", ErrorCode::TooLarge, {"4000000000 triangles"}, small);

  writeFile(dir / "text.obj", "Dear reader,\nthis is a letter.\n");
  expectError(dir / "text.obj", ErrorCode::UnknownFormat);
  EXPECT_FALSE(looksLikeMesh(dir / "text.obj"));
  EXPECT_FALSE(looksLikeMesh(dir / "empty.obj"));
  writeFile(dir / "garbage.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"meshes\": [ {\"prim");
  expectError(dir / "garbage.gltf", ErrorCode::Corrupt);
}

// -------------------------------------------------------------------------------------------
// Progress and cancelling

void expectProgressToOne(const fs::path& file) {
  SCOPED_TRACE(file.filename().string());
  std::vector<double> seen;
  MeshReadOptions options;
  options.progress = [&](double f) {
    seen.push_back(f);
    return true;
  };
  readMeshFile(file, options);
  ASSERT_GE(seen.size(), 2u);
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
  EXPECT_GE(seen.front(), 0.0);
  EXPECT_EQ(seen.back(), 1.0);
}

void expectCancelled(const fs::path& file, const std::function<bool(double)>& progress) {
  SCOPED_TRACE(file.filename().string());
  MeshReadOptions options;
  options.progress = progress;
  try {
    readMeshFile(file, options);
    ADD_FAILURE() << "not cancelled";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::Cancelled) << e.what();
    EXPECT_EQ(e.reason(), "cancelled");
    EXPECT_EQ(e.path(), file);
  }
}

// An ASCII HyperSurface big enough to report progress while it is read, in a folder of the
// calling test's own (CTest runs the tests in parallel processes).
fs::path bigSurf(const std::string& folder) {
  const fs::path dir = test::scratchDir(folder);
  std::string text = "# HyperSurface 0.1 ASCII\nVertices 200000\n";
  for (int i = 0; i < 200000; ++i)
    text += std::to_string(i % 997) + " " + std::to_string(i / 997) + " 0\n";
  text += "Patches 1\n{\nInnerRegion Plane\nOuterRegion Exterior\nTriangles 1\n1 2 998\n}\n";
  writeFile(dir / "big.surf", text);
  return dir / "big.surf";
}

TEST(MeshProgress, RunsToOne) {
  expectProgressToOne(meshes() / "fly_DA1_neuron.ply");
  expectProgressToOne(meshes() / "zebrafish_brain_outline.obj");
  expectProgressToOne(meshes() / "tetrahedron-bin.surf");
  const fs::path big = bigSurf("surf-big-progress");
  expectProgressToOne(big);
  const MeshFile f = readMeshFile(big);
  ASSERT_EQ(f.parts.size(), 1u);
  EXPECT_EQ(f.parts[0].name, "Plane");
  EXPECT_EQ(f.parts[0].mesh.positions.size(), 3u);  // of the 200,000 only the triangle's
}

TEST(MeshProgress, FalseCancels) {
  for (const fs::path& file : {meshes() / "fly_DA1_neuron.ply", meshes() / "fly_neuropil.obj",
                               meshes() / "tetrahedron.surf"}) {
    expectCancelled(file, [](double) { return false; });
    // While assimp (or the HyperSurface reader) reads.
    expectCancelled(file, [](double f) { return f == 0.0; });
    // Stopping on the last call still cancels.
    expectCancelled(file, [](double f) { return f < 1.0; });
  }
  // In the middle of the vertices of a HyperSurface.
  int calls = 0;
  expectCancelled(bigSurf("surf-big-cancel"), [&](double f) {
    ++calls;
    return f == 0.0;
  });
  EXPECT_EQ(calls, 2);
}

TEST(MeshProgress, ACallbackThatThrowsStopsTheRead) {
  MeshReadOptions options;
  options.progress = [](double f) -> bool {
    if (f > 0.0)
      throw std::logic_error("stop here");
    return true;
  };
  EXPECT_THROW(readMeshFile(meshes() / "fly_neuropil.obj", options), std::logic_error);
  EXPECT_THROW(readMeshFile(bigSurf("surf-big-throw"), options), std::logic_error);
}

// assimp has a logger of its own; nothing of it may reach the terminal.
TEST(MeshQuiet, NothingIsPrinted) {
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  for (const auto& entry : fs::directory_iterator(meshes())) {
    try {
      readMeshFile(entry.path());
    } catch (const Error&) {
    }
  }
  const fs::path dir = test::scratchDir("mesh-quiet");
  writeFile(dir / "bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n");
  writeFile(dir / "bad.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"meshes\": [ {\"prim");
  for (const char* name : {"bad.obj", "bad.gltf"}) {
    try {
      readMeshFile(dir / name);
    } catch (const Error&) {
    }
  }
  const std::string out = testing::internal::GetCapturedStdout();
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(out, "");
  EXPECT_EQ(err, "");
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

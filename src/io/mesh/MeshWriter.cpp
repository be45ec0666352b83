#include "io/MeshWriter.h"

#include <algorithm>
#include <cctype>
#include <memory>
#include <new>

#include <assimp/material.h>
#include <assimp/mesh.h>
#include <assimp/scene.h>
#include <assimp/Exporter.hpp>

#include "core/Error.h"
#include "io/AtomicFile.h"

namespace fluxel {

namespace {

// The exporter's id for each format: without a material file for OBJ (a
// second file could not be written atomically with the first).
const char* exporterId(const std::string& format) {
  if (format == "obj")
    return "objnomtl";
  if (format == "ply")
    return "plyb";
  return "stlb";
}

// One mesh, one material, one node: what every exporter expects.
std::unique_ptr<aiScene> makeScene(const TriangleMesh& mesh) {
  auto scene = std::make_unique<aiScene>();
  scene->mRootNode = new aiNode();
  scene->mRootNode->mName = "surface";
  scene->mRootNode->mNumMeshes = 1;
  scene->mRootNode->mMeshes = new unsigned int[1]{0};
  scene->mNumMaterials = 1;
  scene->mMaterials = new aiMaterial* [1] { new aiMaterial() };
  scene->mNumMeshes = 1;
  scene->mMeshes = new aiMesh* [1] { new aiMesh() };
  aiMesh& m = *scene->mMeshes[0];
  m.mName = "surface";
  m.mMaterialIndex = 0;
  m.mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  const std::size_t n = mesh.positions.size();
  m.mNumVertices = static_cast<unsigned int>(n);
  m.mVertices = new aiVector3D[n];
  for (std::size_t i = 0; i < n; ++i) {
    const glm::vec3& p = mesh.positions[i];
    m.mVertices[i] = aiVector3D(p.x, p.y, p.z);
  }
  if (mesh.normals.size() == n) {
    m.mNormals = new aiVector3D[n];
    for (std::size_t i = 0; i < n; ++i) {
      const glm::vec3& v = mesh.normals[i];
      m.mNormals[i] = aiVector3D(v.x, v.y, v.z);
    }
  }
  m.mNumFaces = static_cast<unsigned int>(mesh.triangles.size());
  m.mFaces = new aiFace[mesh.triangles.size()];
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    aiFace& f = m.mFaces[t];
    f.mNumIndices = 3;
    f.mIndices =
        new unsigned int[3]{mesh.triangles[t][0], mesh.triangles[t][1], mesh.triangles[t][2]};
  }
  return scene;
}

}  // namespace

std::string meshFormatFor(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".obj" || ext == ".ply" || ext == ".stl")
    return ext.substr(1);
  return {};
}

void writeMeshFile(const TriangleMesh& mesh, const std::filesystem::path& path) {
  const std::string format = meshFormatFor(path);
  if (format.empty()) {
    throw Error(ErrorCode::InvalidArgument, path,
                "is not a mesh file name: use .obj, .ply or .stl");
  }
  if (mesh.triangles.empty())
    throw Error(ErrorCode::InvalidArgument, path, "the mesh to write has no triangles");
  for (const auto& t : mesh.triangles) {
    if (t[0] >= mesh.positions.size() || t[1] >= mesh.positions.size() ||
        t[2] >= mesh.positions.size())
      throw Error(ErrorCode::InvalidArgument, path, "the mesh to write has an index out of range");
  }
  std::unique_ptr<aiScene> scene;
  try {
    scene = makeScene(mesh);
  } catch (const std::bad_alloc&) {
    throw Error(ErrorCode::TooLarge, path, "not enough memory to write the mesh");
  }
  writeFileAtomically(path, [&](const std::filesystem::path& temp) {
    Assimp::Exporter exporter;
    if (exporter.Export(scene.get(), exporterId(format), temp.string()) != aiReturn_SUCCESS) {
      throw Error(ErrorCode::WriteFailed, path,
                  std::string("cannot write the mesh: ") + exporter.GetErrorString());
    }
  });
}

}  // namespace fluxel

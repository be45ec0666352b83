#pragma once

// Meshes read by assimp (OBJ, PLY, STL, glTF, glb) are read in the helper
// program fluxel-mesh (AssimpHelper.cpp): assimp allocates what damaged
// headers claim and reads and writes out of bounds on some damaged files,
// and neither may take the viewer with it. This is what the mesh reader
// (MeshReader.cpp) and the helper say to each other over their socket, in
// the machine's byte order:
// - the reader sends a Request, then `hintSize` bytes of the format's name
//   as assimp knows it ("obj", "ply", "stl", "glb"; "gltf" is read from
//   disk, beside its buffers) and `pathSize` bytes of the file's path;
// - the helper answers with Messages: any number of kProgress, then one
//   kDone or kFailed. kFailed is followed by `size` bytes of the reason;
//   kDone by the pieces: a PieceHeader each, then its positions and normals
//   (3 floats a vertex, normals only when it has them) and its triangles (3
//   vertex indices each).
#include <array>
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

namespace fluxel::meshio {

constexpr std::uint32_t kMeshMagic = 0x484d4c46;  // "FLMH"
constexpr std::uint64_t kMaxRequestText = 65536;  // a hint or a path

struct MeshRequest {
  std::uint32_t magic = kMeshMagic;
  std::uint32_t reserved = 0;
  // What the helper may allocate for this file, on top of what it uses at
  // rest (its address space is limited to that while it reads).
  std::uint64_t memoryLimit = 0;
  std::uint64_t hintSize = 0, pathSize = 0;
};

struct MeshMessage {
  enum Kind : std::uint32_t { kProgress = 1, kDone = 2, kFailed = 3 };
  std::uint32_t kind = kProgress;
  std::uint32_t code = 0;     // ErrorCode when kFailed
  double fraction = 0.0;      // kProgress: 0 to 1
  std::uint64_t size = 0;     // kFailed: the reason's bytes; kDone: the pieces
  std::uint64_t dropped = 0;  // kDone: faces left out (points and lines)
};

struct PieceHeader {
  std::uint64_t vertices = 0, triangles = 0, hasNormals = 0;
};

// One mesh of the file, after triangulation, welding and the node
// transforms: what assimp gives, before Fluxel's own checks.
struct ImportedPiece {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;  // empty, or one per position as the file gives them
  std::vector<std::array<std::uint32_t, 3>> triangles;
};

struct ImportedScene {
  std::vector<ImportedPiece> pieces;
  std::uint64_t dropped = 0;  // faces that are points or lines
};

}  // namespace fluxel::meshio

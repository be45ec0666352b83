#pragma once

#include <filesystem>
#include <string>

#include "core/Mesh.h"

namespace fluxel {

// Writes a mesh as Wavefront OBJ (text: positions, normals, faces),
// binary PLY (positions, normals, faces) or binary STL (triangles and their
// face normals; STL has no shared vertices, readers weld equal corners),
// chosen by the extension of `path` (.obj, .ply, .stl, any case), through
// assimp's exporters. Coordinates are written as they are (the world frame,
// µm). The file is written atomically (io/AtomicFile.h). Errors are Error
// naming the file: InvalidArgument for another extension or a mesh without
// triangles (or an index out of range), WriteFailed when it cannot be
// written.
void writeMeshFile(const TriangleMesh& mesh, const std::filesystem::path& path);

// The format writeMeshFile picks for `path` ("obj", "ply", "stl"), or empty.
std::string meshFormatFor(const std::filesystem::path& path);

}  // namespace fluxel

// Pieces shared by the mesh readers of src/io/mesh (not part of the io API).
#pragma once

#include <cstddef>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

#include "io/MeshReader.h"
#include "io/mesh/AssimpProtocol.h"

namespace fluxel::meshio {

// Reports progress to the caller's callback and turns a `false` into Error(Cancelled).
class Progress {
 public:
  Progress(const std::filesystem::path& path, const std::function<bool(double)>& callback)
      : path_(path), callback_(callback) {}

  // Throws Error(Cancelled) when the callback returns false (and what it throws).
  void report(double fraction);
  // For callers that must not throw (assimp's progress handler): false when the read is to
  // stop; what the callback threw is kept for rethrow().
  bool reportNoThrow(double fraction) noexcept;
  bool cancelled() const { return cancelled_; }
  double last() const { return last_; }  // the fraction last reported
  // After reportNoThrow: rethrows the callback's exception, or throws Error(Cancelled).
  void throwIfCancelled() const;

 private:
  const std::filesystem::path& path_;
  const std::function<bool(double)>& callback_;
  bool cancelled_ = false;
  double last_ = 0.0;
  std::exception_ptr thrown_;
};

// count × bytesEach, throwing Error(TooLarge) naming `file` when it overflows or exceeds the
// memory budget of `options`. `what` names the counted things ("vertices") for the message.
std::size_t checkedMeshBytes(const std::filesystem::path& file, std::uint64_t count,
                             std::size_t bytesEach, std::string_view what,
                             const MeshReadOptions& options);

// The meshes of `path` read by assimp in the helper program fluxel-mesh
// (AssimpClient.cpp): `hint` is the format as assimp knows it ("obj",
// "ply", "stl", "glb"; "gltf" is read from disk), `label` names it in
// messages ("Wavefront OBJ").
ImportedScene importInHelper(const std::filesystem::path& path, const std::string& hint,
                             const char* label, std::uintmax_t fileSize,
                             const MeshReadOptions& options, Progress& progress);

// Amira HyperSurface, ASCII or BINARY, from the whole content of the file.
MeshFile readSurf(const std::filesystem::path& path, std::string_view content,
                  const MeshReadOptions& options, Progress& progress);

}  // namespace fluxel::meshio

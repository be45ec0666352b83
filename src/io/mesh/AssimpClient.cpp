// The mesh reader's side of the helper program fluxel-mesh
// (AssimpProtocol.h, AssimpHelper.cpp): a helper from the pool, the
// request, progress and Cancel while it reads, and its answer checked:
// every size against the budget before it is allocated.
#include <algorithm>
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>

#include "core/Error.h"
#include "io/HelperProcess.h"
#include "io/MemoryBudget.h"
#include "io/mesh/AssimpProtocol.h"
#include "io/mesh/MeshInternal.h"

namespace fluxel::meshio {

namespace fs = std::filesystem;

namespace {

// How long the helper may go without a word (progress or answer) before it
// is given up as stuck.
constexpr int kSilentSeconds = 300;
// How often the reader looks at its own progress callback (for Cancel)
// while the helper works.
constexpr int kPollMilliseconds = 100;

helper::Pool& meshHelpers() {
  static helper::Pool helpers;
  return helpers;
}

helper::Process startMeshHelper(const fs::path& path) {
#ifdef FLUXEL_MESH_HELPER_BUILT
  const char* built = FLUXEL_MESH_HELPER_BUILT;
#else
  const char* built = nullptr;
#endif
  return helper::startFor({"FLUXEL_MESH_HELPER", "fluxel-mesh", built, "mesh", kSilentSeconds},
                          path, "this mesh is read");
}

// What the helper may allocate for a file: the reader's own budget, and no
// more than a mesh of the file's size can need. assimp's structures take a
// few times what the file holds (a binary STL's 50 bytes a triangle become
// about 110, then copies while welding); a glTF's buffers are files of
// their own, so only the budget bounds it.
constexpr std::uint64_t kHelperBytesPerFileByte = 64;
constexpr std::uint64_t kHelperBaseBytes = std::uint64_t{256} << 20;

struct HelperLimit {
  std::uint64_t bytes = 0;
  bool bySize = false;  // set by the file's size rather than the budget
};

HelperLimit helperMemoryLimit(const MeshReadOptions& options, bool gltf, std::uintmax_t fileSize) {
  std::uint64_t budget = options.memoryLimit;
  if (budget == 0)
    budget = defaultMemoryLimit();
  if (budget == 0)
    budget = availableMemory();
  if (gltf)
    return {budget, false};
  const double bySize = static_cast<double>(fileSize) * kHelperBytesPerFileByte + kHelperBaseBytes;
  if (bySize >= static_cast<double>(budget))
    return {budget, false};
  return {static_cast<std::uint64_t>(bySize), true};
}

// A helper that is gone (it crashed, or was stopped) or stuck: what the
// user is told.
[[noreturn]] void throwHelperLost(const fs::path& path, const char* format, bool stuck) {
  throw Error(ErrorCode::Corrupt, path,
              std::string("the ") + format + " content is damaged: the importer (assimp) " +
                  (stuck ? "did not finish within " + std::to_string(kSilentSeconds) + " s"
                         : std::string("crashed on it")));
}

// Reads a piece's counts and data from the helper, each size checked
// against the budget before it is allocated.
bool receivePiece(int socket, const fs::path& path, const MeshReadOptions& options,
                  ImportedPiece& piece) {
  PieceHeader header;
  if (!helper::receiveAll(socket, &header, sizeof header))
    return false;
  checkedMeshBytes(path, header.vertices, 2 * sizeof(glm::vec3),
                   "the " + std::to_string(header.vertices) + " vertices of the mesh", options);
  checkedMeshBytes(path, header.triangles, sizeof(std::array<std::uint32_t, 3>),
                   "the " + std::to_string(header.triangles) + " faces of the mesh", options);
  piece.positions.resize(header.vertices);
  piece.normals.resize(header.hasNormals ? header.vertices : 0);
  piece.triangles.resize(header.triangles);
  return helper::receiveAll(socket, piece.positions.data(),
                            piece.positions.size() * sizeof(glm::vec3)) &&
         helper::receiveAll(socket, piece.normals.data(),
                            piece.normals.size() * sizeof(glm::vec3)) &&
         helper::receiveAll(socket, piece.triangles.data(),
                            piece.triangles.size() * sizeof(piece.triangles[0]));
}

// Sends the request; false when the helper is gone (an idle one may have
// been stopped since it was last used).
bool sendMeshRequest(const helper::Process& h, const fs::path& path, const std::string& hint,
                     std::uint64_t memoryLimit) {
  const std::string name = path.string();
  MeshRequest request;
  request.memoryLimit = memoryLimit;
  request.hintSize = hint.size();
  request.pathSize = name.size();
  return helper::sendAll(h.socket, &request, sizeof request) &&
         helper::sendAll(h.socket, hint.data(), hint.size()) &&
         helper::sendAll(h.socket, name.data(), name.size());
}

}  // namespace

ImportedScene importInHelper(const fs::path& path, const std::string& hint, const char* label,
                             std::uintmax_t fileSize, const MeshReadOptions& options,
                             Progress& progress) {
  const fs::path absolute = fs::absolute(path);
  const HelperLimit limit = helperMemoryLimit(options, hint == "gltf", fileSize);
  helper::Process h;
  bool pooled = meshHelpers().take(h);
  if (!pooled)
    h = startMeshHelper(path);
  while (!sendMeshRequest(h, absolute, hint, limit.bytes)) {
    helper::retire(h);
    if (!pooled)
      throwHelperLost(path, label, false);
    pooled = false;
    h = startMeshHelper(path);
  }
  bool given = false;  // back in the pool: no longer ours to end
  try {
    int silent = 0;
    for (;;) {
      if (!helper::waitReadable(h.socket, kPollMilliseconds)) {
        progress.report(progress.last());  // throws Error(Cancelled) on Cancel
        silent += kPollMilliseconds;
        if (silent >= kSilentSeconds * 1000)
          throwHelperLost(path, label, true);
        continue;
      }
      silent = 0;
      MeshMessage message;
      if (!helper::receiveAll(h.socket, &message, sizeof message))
        throwHelperLost(path, label, false);
      if (message.kind == MeshMessage::kProgress) {
        progress.report(std::clamp(message.fraction, 0.0, 0.95));
        continue;
      }
      if (message.kind == MeshMessage::kFailed) {
        if (message.size > kMaxRequestText)
          throwHelperLost(path, label, false);
        std::string reason(message.size, '\0');
        if (!helper::receiveAll(h.socket, reason.data(), reason.size()))
          throwHelperLost(path, label, false);
        // The helper is ready for the next file, unless it ran out of
        // memory (its heap then is what it is; a sanitized helper's
        // watchdog even ends it): that one is ended below.
        if (message.code != static_cast<std::uint32_t>(ErrorCode::TooLarge)) {
          meshHelpers().give(h);
          given = true;
        }
        const bool known = message.code <= static_cast<std::uint32_t>(ErrorCode::Cancelled);
        const ErrorCode code = known ? static_cast<ErrorCode>(message.code) : ErrorCode::Corrupt;
        if (code == ErrorCode::TooLarge && reason.empty() && limit.bySize) {
          throw Error(ErrorCode::Corrupt, path,
                      "reading this " + humanBytes(static_cast<double>(fileSize)) +
                          " mesh took more than " + humanBytes(static_cast<double>(limit.bytes)) +
                          ", more than a mesh of its size can need (" +
                          std::to_string(kHelperBytesPerFileByte) + " times its size and " +
                          humanBytes(static_cast<double>(kHelperBaseBytes)) +
                          "); the file's header is damaged");
        }
        if (code == ErrorCode::TooLarge && reason.empty()) {
          reason =
              "reading the mesh took more than the " +
              humanBytes(static_cast<double>(limit.bytes)) +
              (options.memoryLimit > 0 || defaultMemoryLimit() > 0 ? " allowed by the memory limit"
                                                                   : " of memory it may take");
        }
        throw Error(code, path, reason);
      }
      if (message.kind != MeshMessage::kDone)
        throwHelperLost(path, label, false);
      ImportedScene scene;
      scene.dropped = message.dropped;
      checkedMeshBytes(path, message.size, sizeof(ImportedPiece),
                       "the " + std::to_string(message.size) + " meshes of the file", options);
      scene.pieces.resize(message.size);
      for (ImportedPiece& piece : scene.pieces) {
        if (!receivePiece(h.socket, path, options, piece))
          throwHelperLost(path, label, false);
      }
      meshHelpers().give(h);
      return scene;
    }
  } catch (...) {
    // A helper given back answered and waits for the next file (ending it
    // too would close a socket the pool holds, whose number the process
    // may since have given to another file); anything else (cancel, lost,
    // a size refused mid-answer, out of memory) ends it.
    if (!given)
      helper::retire(h);
    throw;
  }
}

}  // namespace fluxel::meshio

// fluxel-mesh: reads mesh files with assimp for the mesh reader in a process
// of its own (AssimpProtocol.h), one request after another on standard
// input, each answered on standard output (one socket), until the input
// ends. assimp is used without a logger (its DefaultLogger is never created,
// so it writes nothing), and its post-processing only triangulates, welds
// equal vertices and applies the node transforms: no generated normals, no
// flips, no change of axes or units.
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <iterator>
#include <mutex>
#include <new>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>
#include <assimp/ProgressHandler.hpp>

#include "core/Error.h"
#include "core/ProcessInfo.h"
#include "io/HelperProcess.h"
#include "io/mesh/AssimpProtocol.h"

namespace fluxel::meshio {
namespace {

namespace fs = std::filesystem;

// Whether a sanitizer runs this program: their shadow memory needs an
// address space far beyond any limit set here, and their runtimes bring
// their own operator new.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define FLUXEL_HELPER_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define FLUXEL_HELPER_SANITIZED 1
#endif
#endif
#ifdef FLUXEL_HELPER_SANITIZED
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

// Whether an allocation failed during this request: assimp turns the
// std::bad_alloc into an error of its own ("no suitable reader"), so the
// allocations are watched here (operator new below).
std::atomic<bool> outOfMemory{false};

// Under a sanitizer, whose shadow memory rules out an address-space limit,
// a watchdog holds the limit instead: while a file is imported, resident
// memory past `rssCeiling` ends the helper after a "too large" answer
// (the reader replaces a helper that is gone). `sending` keeps its answer
// and the main thread's messages apart.
std::mutex sending;
bool importing = false;  // under `sending`
std::atomic<std::uint64_t> rssCeiling{0};

bool sendFailure(ErrorCode code, const std::string& reason);

void watchResidentMemory() {
  static std::once_flag started;
  std::call_once(started, [] {
    std::thread([] {
      for (;;) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        const std::uint64_t ceiling = rssCeiling.load();
        if (ceiling == 0 || processStatusBytes("VmRSS:") <= ceiling)
          continue;
        std::lock_guard lock(sending);
        if (!importing)
          continue;
        sendFailure(ErrorCode::TooLarge, {});
        std::_Exit(0);
      }
    }).detach();
  });
}

// Lets this process allocate `bytes` more than it holds now: an allocation
// past that fails (std::bad_alloc) rather than growing without bound.
void limitMemory(std::uint64_t bytes) {
  if (kSanitized && bytes > 0) {
    rssCeiling = processStatusBytes("VmRSS:") + bytes;
    watchResidentMemory();
  }
  if (kSanitized || bytes == 0)
    return;
  rlimit limit{};
  if (::getrlimit(RLIMIT_AS, &limit) != 0)
    return;
  const std::uint64_t wanted = processStatusBytes("VmSize:") + bytes;
  limit.rlim_cur = limit.rlim_max == RLIM_INFINITY
                       ? static_cast<rlim_t>(wanted)
                       : std::min<rlim_t>(limit.rlim_max, static_cast<rlim_t>(wanted));
  ::setrlimit(RLIMIT_AS, &limit);
}

// Sends assimp's progress to the reader.
class ProgressBridge : public Assimp::ProgressHandler {
 public:
  bool Update(float percentage) override {
    if (percentage >= 0.0f) {
      // Reading and post-processing each count from 0 to 1: report the furthest so far.
      last_ = std::max(last_, 0.95 * std::clamp(static_cast<double>(percentage), 0.0, 1.0));
    }
    MeshMessage message;
    message.fraction = last_;
    // A reader gone away stops the read.
    std::lock_guard lock(sending);
    return helper::sendAll(STDOUT_FILENO, &message, sizeof message);
  }

 private:
  double last_ = 0.0;
};

// The importer owns its progress handler; ours lives on the stack, so it is handed back
// (replaced by assimp's default) before either goes away.
struct HandlerRelease {
  Assimp::Importer& importer;
  ~HandlerRelease() { importer.SetProgressHandler(nullptr); }
};

std::string replaceAll(std::string text, std::string_view from, std::string_view to) {
  if (from.empty())
    return text;
  for (std::size_t at = text.find(from); at != std::string::npos;
       at = text.find(from, at + to.size())) {
    text.replace(at, from.size(), to);
  }
  return text;
}

std::string lower(std::string_view text) {
  std::string out(text);
  for (char& c : out)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

[[noreturn]] void throwAssimpError(const fs::path& path, std::string message) {
  // assimp names a file read from memory "$$$___magic___$$$.<ext>".
  const std::size_t magic = message.find("$$$___magic___$$$");
  if (magic != std::string::npos) {
    std::size_t end = magic + 17;
    while (end < message.size() &&
           (std::isalnum(static_cast<unsigned char>(message[end])) || message[end] == '.'))
      ++end;
    message.replace(magic, end - magic, path.filename().string());
  }
  while (!message.empty() && (message.back() == '\n' || message.back() == ' '))
    message.pop_back();
  const std::string text = lower(message);
  // The content was recognised (by its magic or first lines), but assimp's importer for it
  // rejects it (a glTF whose JSON is cut, for example).
  if (text.find("no suitable reader") != std::string::npos)
    throw Error(ErrorCode::Corrupt, path, "the mesh content is damaged");
  if (text.find("bad_alloc") != std::string::npos || text.find("bad alloc") != std::string::npos)
    throw std::bad_alloc();
  ErrorCode code = ErrorCode::Corrupt;
  for (const char* hint : {"unexpected end", "end of file", "eof", "truncated", "too small",
                           "premature", "out of data", "not enough", "too short"}) {
    if (text.find(hint) != std::string::npos)
      code = ErrorCode::Truncated;
  }
  throw Error(code, path,
              message.empty() ? std::string("the mesh cannot be read")
                              : "the mesh cannot be read: " + replaceAll(message, "\n", "; "));
}

ImportedScene importHere(const fs::path& path, const std::string& hint) {
  Assimp::Importer importer;
  ProgressBridge bridge;
  importer.SetProgressHandler(&bridge);
  const HandlerRelease release{importer};

  // Read without post-processing first: welding (JoinIdenticalVertices) compares positions,
  // and would merge a vertex that is not a number into another one.
  const aiScene* scene = nullptr;
  if (hint == "gltf") {
    // A .gltf names its buffers by paths relative to itself: read it from disk.
    scene = importer.ReadFile(path.string(), 0);
  } else {
    // From memory, with the format the reader recognised as the hint (not the file's
    // extension).
    std::ifstream in(path, std::ios::binary);
    if (!in)
      throw Error(ErrorCode::Unreadable, path, "cannot open the file for reading");
    const std::string content((std::istreambuf_iterator<char>(in)),
                              std::istreambuf_iterator<char>());
    scene = importer.ReadFileFromMemory(content.data(), content.size(), 0, hint.c_str());
  }
  if (!scene && outOfMemory)
    throw std::bad_alloc();
  if (!scene)
    throwAssimpError(path, importer.GetErrorString());
  if (scene->mNumMeshes == 0)
    throw Error(ErrorCode::Inconsistent, path, "the file holds no triangles");
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* src = scene->mMeshes[m];
    for (unsigned v = 0; src->mVertices && v < src->mNumVertices; ++v) {
      const aiVector3D& p = src->mVertices[v];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
        char text[160];
        std::snprintf(text, sizeof text,
                      "a vertex has a coordinate that is not a number (%g %g %g)",
                      static_cast<double>(p.x), static_cast<double>(p.y), static_cast<double>(p.z));
        throw Error(ErrorCode::Corrupt, path, text);
      }
    }
  }
  scene = importer.ApplyPostProcessing(aiProcess_ValidateDataStructure | aiProcess_Triangulate |
                                       aiProcess_JoinIdenticalVertices |
                                       aiProcess_PreTransformVertices);
  if (!scene && outOfMemory)
    throw std::bad_alloc();
  if (!scene)
    throwAssimpError(path, importer.GetErrorString());

  ImportedScene out;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* src = scene->mMeshes[m];
    ImportedPiece piece;
    piece.positions.reserve(src->mNumVertices);
    for (unsigned v = 0; src->mVertices && v < src->mNumVertices; ++v) {
      const aiVector3D& p = src->mVertices[v];
      piece.positions.emplace_back(p.x, p.y, p.z);
    }
    if (src->HasNormals()) {
      piece.normals.reserve(src->mNumVertices);
      for (unsigned v = 0; v < src->mNumVertices; ++v) {
        const aiVector3D& n = src->mNormals[v];
        piece.normals.emplace_back(n.x, n.y, n.z);
      }
    }
    for (unsigned f = 0; f < src->mNumFaces; ++f) {
      const aiFace& face = src->mFaces[f];
      if (face.mNumIndices != 3) {
        ++out.dropped;
        continue;
      }
      piece.triangles.push_back({face.mIndices[0], face.mIndices[1], face.mIndices[2]});
    }
    out.pieces.push_back(std::move(piece));
  }
  return out;
}

bool sendFailure(ErrorCode code, const std::string& reason) {
  MeshMessage message;
  message.kind = MeshMessage::kFailed;
  message.code = static_cast<std::uint32_t>(code);
  message.size = reason.size();
  return helper::sendAll(STDOUT_FILENO, &message, sizeof message) &&
         helper::sendAll(STDOUT_FILENO, reason.data(), reason.size());
}

bool sendScene(const ImportedScene& scene) {
  MeshMessage message;
  message.kind = MeshMessage::kDone;
  message.size = scene.pieces.size();
  message.dropped = scene.dropped;
  if (!helper::sendAll(STDOUT_FILENO, &message, sizeof message))
    return false;
  for (const ImportedPiece& piece : scene.pieces) {
    const PieceHeader header{piece.positions.size(), piece.triangles.size(),
                             piece.normals.empty() ? 0u : 1u};
    if (!helper::sendAll(STDOUT_FILENO, &header, sizeof header) ||
        !helper::sendAll(STDOUT_FILENO, piece.positions.data(),
                         piece.positions.size() * sizeof(glm::vec3)) ||
        !helper::sendAll(STDOUT_FILENO, piece.normals.data(),
                         piece.normals.size() * sizeof(glm::vec3)) ||
        !helper::sendAll(STDOUT_FILENO, piece.triangles.data(),
                         piece.triangles.size() * sizeof(piece.triangles[0])))
      return false;
  }
  return true;
}

}  // namespace
}  // namespace fluxel::meshio

#ifndef FLUXEL_HELPER_SANITIZED
// Every allocation of this program, as the standard one, noting a failure
// (the aligned and nothrow forms call these).
void* operator new(std::size_t size) {
  if (void* p = std::malloc(size ? size : 1))
    return p;
  fluxel::meshio::outOfMemory = true;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  return ::operator new(size);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
#endif

int main() {
  using namespace fluxel;
  using namespace fluxel::meshio;
  for (;;) {
    MeshRequest request;
    if (!helper::receiveAll(STDIN_FILENO, &request, sizeof request))
      return 0;  // the reader closed the socket: done
    if (request.magic != kMeshMagic || request.hintSize > kMaxRequestText ||
        request.pathSize > kMaxRequestText)
      return 2;
    std::string hint(request.hintSize, '\0'), path(request.pathSize, '\0');
    if (!helper::receiveAll(STDIN_FILENO, hint.data(), hint.size()) ||
        !helper::receiveAll(STDIN_FILENO, path.data(), path.size()))
      return 0;
    limitMemory(request.memoryLimit);
    outOfMemory = false;
    bool sent = false;
    // The import's end: the watchdog (sanitized builds) answers no more.
    auto imported = [] {
      std::lock_guard lock(sending);
      importing = false;
    };
    try {
      {
        std::lock_guard lock(sending);
        importing = true;
      }
      ImportedScene scene = importHere(path, hint);
      imported();
      sent = sendScene(scene);
    } catch (const Error& e) {
      imported();
      sent = sendFailure(e.code(), e.reason());
    } catch (const std::bad_alloc&) {
      imported();
      // The reader says what the limit was.
      sent = sendFailure(ErrorCode::TooLarge, {});
    } catch (const std::exception& e) {
      imported();
      sent = sendFailure(ErrorCode::Corrupt,
                         std::string("the mesh cannot be read (") + e.what() + ")");
    }
    if (!sent)
      return 0;
  }
}

#include "io/czi/JxrDecode.h"

#include <spawn.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string>
#include <system_error>
#include <vector>

#include "core/Error.h"
#include "io/czi/JxrProtocol.h"

extern char** environ;

namespace fluxel {

namespace {

namespace fs = std::filesystem;

// How long one image may take to decode before its helper is given up.
constexpr int kDecodeSeconds = 60;

struct Helper {
  pid_t pid = -1;
  int socket = -1;
};

// Ends a helper: closing its socket ends its loop; the kill covers one
// that is stuck.
void retire(const Helper& h) {
  ::close(h.socket);
  ::kill(h.pid, SIGKILL);
  int status = 0;
  while (::waitpid(h.pid, &status, 0) < 0 && errno == EINTR) {
  }
}

// The helpers not decoding at the moment.
class HelperPool {
 public:
  ~HelperPool() {
    for (const Helper& h : idle_)
      retire(h);
  }
  bool take(Helper& h) {
    std::lock_guard lock(mutex_);
    if (idle_.empty())
      return false;
    h = idle_.back();
    idle_.pop_back();
    return true;
  }
  void give(const Helper& h) {
    std::lock_guard lock(mutex_);
    idle_.push_back(h);
  }

 private:
  std::mutex mutex_;
  std::vector<Helper> idle_;
};

HelperPool& pool() {
  static HelperPool helpers;
  return helpers;
}

fs::path helperProgram() {
  if (const char* path = std::getenv("FLUXEL_JXR_HELPER"); path && *path)
    return path;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec && fs::is_regular_file(self.parent_path() / "fluxel-jxr", ec))
    return self.parent_path() / "fluxel-jxr";
#ifdef FLUXEL_JXR_HELPER_BUILT
  if (fs::is_regular_file(FLUXEL_JXR_HELPER_BUILT, ec))
    return FLUXEL_JXR_HELPER_BUILT;
#endif
  return {};
}

Helper start(const fs::path& file, const std::string& what) {
  const fs::path program = helperProgram();
  if (program.empty()) {
    throw Error(ErrorCode::Unsupported, file,
                what +
                    " is JPEG-XR, which is decoded by the helper program fluxel-jxr; it is not "
                    "beside this program (set FLUXEL_JXR_HELPER to where it is)");
  }
  int ends[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, ends) != 0)
    throw Error(ErrorCode::Unreadable, file,
                what + ": could not start the JPEG-XR helper (no socket)");
  // A helper that stops answering is given up rather than waited for.
  const timeval limit{kDecodeSeconds, 0};
  ::setsockopt(ends[0], SOL_SOCKET, SO_RCVTIMEO, &limit, sizeof limit);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, ends[1], STDIN_FILENO);
  posix_spawn_file_actions_adddup2(&actions, ends[1], STDOUT_FILENO);
  std::string name = program.string();
  char* argv[] = {name.data(), nullptr};
  Helper h;
  const int failed = ::posix_spawn(&h.pid, name.c_str(), &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(ends[1]);
  if (failed != 0) {
    ::close(ends[0]);
    throw Error(
        ErrorCode::Unreadable, file,
        what + ": could not start the JPEG-XR helper " + name + " (" + std::strerror(failed) + ")");
  }
  h.socket = ends[0];
  return h;
}

}  // namespace

void decodeJpegXr(std::span<const std::byte> in, std::size_t width, std::size_t height,
                  VoxelType type, std::size_t samples, std::span<std::byte> out,
                  const std::filesystem::path& file, std::string_view what) {
  const std::string block(what);
  if (in.size() > jxr::kMaxStream || out.size() > jxr::kMaxPixels) {
    throw Error(ErrorCode::Unsupported, file,
                block + " is a JPEG-XR image too large to decode (" + std::to_string(in.size()) +
                    " bytes)");
  }
  Helper h;
  if (!pool().take(h))
    h = start(file, block);
  jxr::Request request;
  request.type = static_cast<std::uint32_t>(type);
  request.width = width;
  request.height = height;
  request.samples = samples;
  request.whatSize = std::min<std::size_t>(block.size(), jxr::kMaxWhat);
  request.inSize = in.size();
  request.outSize = out.size();
  jxr::Response response;
  std::string reason;
  auto exchange = [&] {
    if (!jxr::sendAll(h.socket, &request, sizeof request) ||
        !jxr::sendAll(h.socket, block.data(), static_cast<std::size_t>(request.whatSize)) ||
        !jxr::sendAll(h.socket, in.data(), in.size()) ||
        !jxr::receiveAll(h.socket, &response, sizeof response))
      return false;
    if (!response.failed)
      return response.size == out.size() && jxr::receiveAll(h.socket, out.data(), out.size());
    if (response.size > jxr::kMaxWhat + 1024)
      return false;
    reason.resize(response.size);
    return jxr::receiveAll(h.socket, reason.data(), reason.size());
  };
  const bool answered = exchange();
  if (!answered) {
    // The helper crashed on this stream, or stopped answering: damaged
    // data (the helper itself is tested on valid streams).
    retire(h);
    throw Error(ErrorCode::Corrupt, file,
                block +
                    ": JPEG-XR data is damaged: the decoder (jxrlib) crashed on it or did "
                    "not finish");
  }
  pool().give(h);
  if (response.failed) {
    const bool known = response.code <= static_cast<std::uint32_t>(ErrorCode::Cancelled);
    throw Error(known ? static_cast<ErrorCode>(response.code) : ErrorCode::Corrupt, file, reason);
  }
}

}  // namespace fluxel

#pragma once

// Helper programs: libraries that are not hardened against damaged input
// (jxrlib, assimp) run in a process of their own, so that a crash, a runaway
// allocation or a hang there becomes an error naming the file rather than
// the end of the viewer. A helper reads requests on its standard input and
// answers on its standard output, both one socket; the readers keep idle
// helpers for the next request (started once, not per request), and start
// as many as requests run at once.
#include <sys/socket.h>
#include <sys/types.h>

#include <cerrno>
#include <cstddef>
#include <filesystem>
#include <mutex>
#include <string>
#include <vector>

namespace fluxel::helper {

// Moves `size` bytes through `step` (one send or receive of at most n bytes,
// returning how many it moved), retrying interrupted calls: false once the
// other side has gone or a receive timed out.
template <typename Byte, typename Step>
bool moveAll(Byte* data, std::size_t size, Step step) {
  while (size > 0) {
    const ssize_t n = step(data, size);
    if (n < 0 && errno == EINTR)
      continue;
    if (n <= 0)
      return false;
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

// Sends never raise SIGPIPE: a helper gone away is an answer, not a signal.
inline bool sendAll(int socket, const void* data, std::size_t size) {
  return moveAll(static_cast<const char*>(data), size, [socket](const char* p, std::size_t n) {
    return ::send(socket, p, n, MSG_NOSIGNAL);
  });
}

inline bool receiveAll(int socket, void* data, std::size_t size) {
  return moveAll(static_cast<char*>(data), size,
                 [socket](char* p, std::size_t n) { return ::recv(socket, p, n, 0); });
}

// Waits up to `milliseconds` for something to read on `socket`: false when
// nothing came.
bool waitReadable(int socket, int milliseconds);

struct Process {
  pid_t pid = -1;
  int socket = -1;
};

// Ends a helper: closing its socket ends its loop; the kill covers one that
// is stuck.
void retire(const Process& helper);

// The program to run: the one named by the environment variable `variable`,
// else `name` beside the running program, else `built` (where this build
// made it); empty when none exists.
std::filesystem::path findProgram(const char* variable, const char* name, const char* built);

// Starts `program` with its standard input and output on a new socket, whose
// receives time out after `receiveSeconds` (0: never). Throws
// std::system_error on failure.
Process start(const std::filesystem::path& program, int receiveSeconds);

// One helper program: how it is found (findProgram) and named in messages.
struct HelperProgram {
  const char* variable;  // "FLUXEL_MESH_HELPER"
  const char* name;      // "fluxel-mesh"
  const char* built;     // where this build made it, or null
  const char* kind;      // "mesh", "JPEG-XR": "could not start the mesh helper …"
  int receiveSeconds;    // as start()
};

// Finds and starts `program` for reading `file`. Error(Unsupported) naming
// the file when it is not found: "`needs` by the helper program NAME, which
// is not beside this program (set VARIABLE to where it is)";
// Error(Unreadable) when it does not start, after "`what`: " when `what`
// is not empty.
Process startFor(const HelperProgram& program, const std::filesystem::path& file,
                 const std::string& needs, const std::string& what = {});

// The helpers of one program not working at the moment.
class Pool {
 public:
  Pool() = default;
  ~Pool();
  Pool(const Pool&) = delete;
  Pool& operator=(const Pool&) = delete;
  bool take(Process& helper);
  void give(const Process& helper);

 private:
  std::mutex mutex_;
  std::vector<Process> idle_;
};

}  // namespace fluxel::helper

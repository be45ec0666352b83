#include "io/HelperProcess.h"

#include <poll.h>
#include <spawn.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <cstring>
#include <system_error>

#include "core/Error.h"

extern char** environ;

namespace fluxel::helper {

namespace fs = std::filesystem;

bool waitReadable(int socket, int milliseconds) {
  pollfd entry{socket, POLLIN, 0};
  for (;;) {
    const int n = ::poll(&entry, 1, milliseconds);
    if (n < 0 && errno == EINTR)
      continue;
    return n > 0;
  }
}

void retire(const Process& helper) {
  ::close(helper.socket);
  ::kill(helper.pid, SIGKILL);
  int status = 0;
  while (::waitpid(helper.pid, &status, 0) < 0 && errno == EINTR) {
  }
}

fs::path findProgram(const char* variable, const char* name, const char* built) {
  if (const char* path = std::getenv(variable); path && *path)
    return path;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec && fs::is_regular_file(self.parent_path() / name, ec))
    return self.parent_path() / name;
  if (built && *built && fs::is_regular_file(built, ec))
    return built;
  return {};
}

Process start(const fs::path& program, int receiveSeconds) {
  int ends[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, ends) != 0)
    throw std::system_error(errno, std::generic_category(), "no socket");
  // A helper that stops answering is given up rather than waited for.
  if (receiveSeconds > 0) {
    const timeval limit{receiveSeconds, 0};
    ::setsockopt(ends[0], SOL_SOCKET, SO_RCVTIMEO, &limit, sizeof limit);
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, ends[1], STDIN_FILENO);
  posix_spawn_file_actions_adddup2(&actions, ends[1], STDOUT_FILENO);
  std::string name = program.string();
  char* argv[] = {name.data(), nullptr};
  Process helper;
  const int failed = ::posix_spawn(&helper.pid, name.c_str(), &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(ends[1]);
  if (failed != 0) {
    ::close(ends[0]);
    throw std::system_error(failed, std::generic_category());
  }
  helper.socket = ends[0];
  return helper;
}

Process startFor(const HelperProgram& program, const fs::path& file, const std::string& needs,
                 const std::string& what) {
  const fs::path path = findProgram(program.variable, program.name, program.built);
  if (path.empty()) {
    throw Error(ErrorCode::Unsupported, file,
                needs + " by the helper program " + program.name +
                    ", which is not beside this program (set " + program.variable +
                    " to where it is)");
  }
  try {
    return start(path, program.receiveSeconds);
  } catch (const std::system_error& e) {
    throw Error(ErrorCode::Unreadable, file,
                (what.empty() ? std::string() : what + ": ") + "could not start the " +
                    program.kind + " helper " + path.string() + " (" +
                    std::strerror(e.code().value()) + ")");
  }
}

Pool::~Pool() {
  for (const Process& h : idle_)
    retire(h);
}

bool Pool::take(Process& helper) {
  std::lock_guard lock(mutex_);
  if (idle_.empty())
    return false;
  helper = idle_.back();
  idle_.pop_back();
  return true;
}

void Pool::give(const Process& helper) {
  std::lock_guard lock(mutex_);
  idle_.push_back(helper);
}

}  // namespace fluxel::helper

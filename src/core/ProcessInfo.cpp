#include "core/ProcessInfo.h"

#include <fstream>
#include <string>

#if defined(__linux__)
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

namespace fluxel {

std::optional<std::size_t> procField(const char* file, std::string_view key) {
  std::ifstream in(file);
  std::string word;
  while (in >> word) {
    if (word == key) {
      std::size_t kib = 0;
      if (in >> kib)
        return kib * 1024;
      return std::nullopt;
    }
    std::getline(in, word);
  }
  return std::nullopt;
}

std::size_t processStatusBytes(std::string_view key) {
  return procField("/proc/self/status", key).value_or(0);
}

void lowerThreadPriority() {
#if defined(__linux__)
  const auto tid = static_cast<id_t>(::syscall(SYS_gettid));
  (void)::setpriority(PRIO_PROCESS, tid, 10);
#endif
}

}  // namespace fluxel

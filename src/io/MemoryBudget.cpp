#include "io/MemoryBudget.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <optional>
#include <string>
#include <system_error>
#include <utility>

#include <sys/resource.h>

#include "core/Error.h"
#include "core/LargeBuffer.h"
#include "core/ProcessInfo.h"

namespace fluxel {

namespace {

constexpr std::size_t kUnknown = std::numeric_limits<std::size_t>::max() / 4;

// The first number of a file (cgroup limits); nullopt when absent or "max".
std::optional<std::size_t> fileNumber(const char* file) {
  std::ifstream in(file);
  unsigned long long value = 0;
  if (!(in >> value))
    return std::nullopt;
  return static_cast<std::size_t>(value);
}

// A "key value" line of a cgroup's memory.stat.
std::size_t statField(const char* file, std::string_view field) {
  std::ifstream in(file);
  std::string key;
  unsigned long long value = 0;
  while (in >> key >> value) {
    if (key == field)
      return static_cast<std::size_t>(value);
  }
  return 0;
}

// What a limit leaves once `used` is taken off it.
std::size_t leftOf(std::size_t limit, std::size_t used) {
  return limit > used ? limit - used : 0;
}

void takeSmaller(MemoryAvailable& best, std::size_t bytes, const char* limitedBy) {
  if (bytes < best.bytes) {
    best.bytes = bytes;
    best.limitedBy = limitedBy;
  }
}

// A cgroup's limit less what its processes use, the page cache it may drop
// not counted (v2 at the root of the process's view, else v1).
std::optional<std::size_t> cgroupLeft() {
  if (const auto max = fileNumber("/sys/fs/cgroup/memory.max")) {
    const std::size_t used = fileNumber("/sys/fs/cgroup/memory.current").value_or(0);
    const std::size_t cache = statField("/sys/fs/cgroup/memory.stat", "inactive_file");
    return leftOf(*max, used > cache ? used - cache : 0);
  }
  if (const auto max = fileNumber("/sys/fs/cgroup/memory/memory.limit_in_bytes");
      max && *max < (std::size_t{1} << 60)) {
    const std::size_t used = fileNumber("/sys/fs/cgroup/memory/memory.usage_in_bytes").value_or(0);
    const std::size_t cache = statField("/sys/fs/cgroup/memory/memory.stat", "total_inactive_file");
    return leftOf(*max, used > cache ? used - cache : 0);
  }
  return std::nullopt;
}

}  // namespace

MemoryAvailable memoryAvailable() {
  MemoryAvailable best{kUnknown, "of free memory"};
  if (const auto free = procField("/proc/meminfo", "MemAvailable:"))
    best.bytes = *free;
  rlimit limit{};
  if (::getrlimit(RLIMIT_AS, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY) {
    const std::size_t used = procField("/proc/self/status", "VmSize:").value_or(0);
    takeSmaller(best, leftOf(limit.rlim_cur, used),
                "left under the process's address-space limit, ulimit -v");
  }
  if (::getrlimit(RLIMIT_DATA, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY) {
    const std::size_t used = procField("/proc/self/status", "VmData:").value_or(0);
    takeSmaller(best, leftOf(limit.rlim_cur, used),
                "left under the process's data-size limit, ulimit -d");
  }
  if (const auto left = cgroupLeft())
    takeSmaller(best, *left, "left under its control group's memory limit");
  return best;
}

std::size_t availableMemory() {
  return memoryAvailable().bytes;
}

namespace {
std::atomic<std::size_t> memoryLimitSet{0};
thread_local std::size_t lastClaim = 0;

// The budget of a check: the limit given, else the one set, else the memory
// available; in words for messages.
MemoryAvailable budgetOf(std::size_t memoryLimit) {
  if (!memoryLimit)
    memoryLimit = memoryLimitSet.load();
  if (memoryLimit)
    return {memoryLimit, "allowed by the memory limit"};
  return memoryAvailable();
}

std::string describe(const MemoryAvailable& budget) {
  return humanBytes(static_cast<double>(budget.bytes)) + " " + budget.limitedBy;
}

}  // namespace

std::size_t defaultMemoryLimit() {
  return memoryLimitSet.load();
}

void setDefaultMemoryLimit(std::size_t bytes) {
  memoryLimitSet = bytes;
  // Freed buffers kept for reuse are resident beyond what the budget counts.
  setLargeBufferReserve(bytes ? std::min(kLargeReserve, bytes / 8) : kLargeReserve);
}

void forgetCheckedClaim() {
  lastClaim = 0;
}

Error outOfMemoryError(const std::filesystem::path& file, const ReadOptions& options) {
  const MemoryAvailable budget = budgetOf(options.memoryLimit);
  std::string reason = "memory ran out while reading it";
  if (lastClaim)
    reason += ": its " + humanBytes(static_cast<double>(lastClaim)) + " did not fit";
  reason += " (" + describe(budget);
  if (budget.limitedBy == "allowed by the memory limit")
    reason += ", but " + describe(memoryAvailable());  // a limit set above what there is
  reason +=
      "); close other programs, read a smaller series or level, or use a computer with more "
      "memory";
  return Error(ErrorCode::TooLarge, file, reason);
}

namespace {
std::atomic<std::size_t> frameBudgetSet{0};
}  // namespace

std::size_t defaultFrameBudget() {
  if (const std::size_t set = frameBudgetSet.load())
    return set;
  if (const char* env = std::getenv("FLUXEL_FRAME_MEMORY")) {
    if (const auto bytes = parseByteSize(env); bytes && *bytes > 0)
      return *bytes;
  }
  if (const std::size_t limit = memoryLimitSet.load())
    return std::min(limit, availableMemory()) / 4;
  return availableMemory() / 4;
}

void setDefaultFrameBudget(std::size_t bytes) {
  frameBudgetSet = bytes;
}

std::optional<std::size_t> parseByteSize(std::string_view text) {
  std::string t(text);
  char* end = nullptr;
  const double number = std::strtod(t.c_str(), &end);
  if (end == t.c_str() || !(number >= 0.0))
    return std::nullopt;
  std::string unit(end);
  std::erase(unit, ' ');
  for (char& ch : unit)
    ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  if (unit.ends_with("ib"))
    unit.erase(unit.size() - 2);
  else if (unit.size() > 1 && unit.back() == 'b')
    unit.pop_back();
  static const std::pair<const char*, double> scales[] = {
      {"", 1.0},        {"b", 1.0},          {"k", 1024.0},
      {"m", 1048576.0}, {"g", 1073741824.0}, {"t", 1099511627776.0}};
  for (const auto& [name, scale] : scales) {
    if (unit == name) {
      const double bytes = number * scale;
      if (bytes > 1.8e19)
        return std::nullopt;
      return static_cast<std::size_t>(bytes);
    }
  }
  return std::nullopt;
}

std::string humanBytes(double bytes) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  int u = 0;
  while (bytes >= 1024.0 && u < 6) {
    bytes /= 1024.0;
    ++u;
  }
  char text[64];
  std::snprintf(text, sizeof text, "%.1f %s", bytes, units[u]);
  return text;
}

std::size_t checkedItemBytes(const std::filesystem::path& file, std::uint64_t count,
                             std::size_t bytesEach, std::string_view what,
                             std::size_t memoryLimit) {
  const double approx = static_cast<double>(count) * static_cast<double>(bytesEach);
  if (count > std::numeric_limits<std::size_t>::max() ||
      (bytesEach != 0 && count > std::numeric_limits<std::size_t>::max() / bytesEach)) {
    throw Error(
        ErrorCode::TooLarge, file,
        std::string(what) + ": " + humanBytes(approx) + " of memory needed, which no computer has");
  }
  const std::size_t total = static_cast<std::size_t>(count) * bytesEach;
  const MemoryAvailable budget = budgetOf(memoryLimit);
  if (total > budget.bytes) {
    throw Error(ErrorCode::TooLarge, file,
                std::string(what) + ": " + humanBytes(approx) +
                    " of memory needed, more than the memory available (" + describe(budget) + ")");
  }
  lastClaim = total;
  return total;
}

std::size_t checkedByteCount(const std::filesystem::path& file,
                             std::initializer_list<std::size_t> factors,
                             const ReadOptions& options) {
  std::size_t total = 1;
  double approx = 1.0;
  bool overflow = false;
  for (std::size_t f : factors) {
    approx *= static_cast<double>(f);
    if (f != 0 && total > std::numeric_limits<std::size_t>::max() / f)
      overflow = true;
    total *= f;
  }
  if (overflow) {
    throw Error(ErrorCode::TooLarge, file,
                "declared image size (" + humanBytes(approx) + ") is absurd");
  }
  const MemoryAvailable budget = budgetOf(options.memoryLimit);
  if (total > budget.bytes) {
    throw Error(ErrorCode::TooLarge, file,
                "declared image size " + humanBytes(approx) + " exceeds the memory available (" +
                    describe(budget) + ")");
  }
  lastClaim = total;
  return total;
}

void requireFileSize(const std::filesystem::path& file, std::size_t needed) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(file, ec);
  if (ec)
    throw Error(ErrorCode::Unreadable, file, "cannot get the file size: " + ec.message());
  if (size < needed) {
    throw Error(ErrorCode::Truncated, file,
                "file holds " + std::to_string(size) + " bytes but its header declares " +
                    std::to_string(needed) + " bytes of data");
  }
}

}  // namespace fluxel

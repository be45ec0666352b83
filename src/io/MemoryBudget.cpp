#include "io/MemoryBudget.h"

#include <atomic>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <string>
#include <system_error>
#include <utility>

#include "core/Error.h"

namespace fluxel {

std::size_t availableMemory() {
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  std::size_t kib = 0;
  std::string unit;
  while (meminfo >> key >> kib >> unit) {
    if (key == "MemAvailable:")
      return kib * 1024;
  }
  return std::numeric_limits<std::size_t>::max() / 4;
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
  const std::size_t budget = memoryLimit ? memoryLimit : availableMemory();
  if (total > budget) {
    throw Error(ErrorCode::TooLarge, file,
                std::string(what) + ": " + humanBytes(approx) +
                    " of memory needed, more than the " + humanBytes(static_cast<double>(budget)) +
                    " available");
  }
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
  const std::size_t budget = options.memoryLimit ? options.memoryLimit : availableMemory();
  if (total > budget) {
    throw Error(ErrorCode::TooLarge, file,
                "declared image size " + humanBytes(approx) + " exceeds the memory available (" +
                    humanBytes(static_cast<double>(budget)) + ")");
  }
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

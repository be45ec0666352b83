#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>

#include "core/Error.h"
#include "io/ReadOptions.h"

namespace fluxel {

// Bytes this process can still allocate, and what sets that bound.
struct MemoryAvailable {
  std::size_t bytes = 0;
  // In words, after the size in messages: "of free memory", "left under the
  // process's address-space limit, ulimit -v", ...
  std::string limitedBy;
};

// The smallest of: what the system can give without swapping (MemAvailable
// on Linux), what the process's address-space and data limits (RLIMIT_AS,
// RLIMIT_DATA) leave of what it already uses, and what its control group's
// memory limit (cgroup v2 memory.max) leaves.
MemoryAvailable memoryAvailable();
std::size_t availableMemory();  // memoryAvailable().bytes

// The memory a reader may allocate when ReadOptions::memoryLimit is 0
// (--memory-limit): what was set here, else 0 (the memory available).
std::size_t defaultMemoryLimit();
void setDefaultMemoryLimit(std::size_t bytes);  // 0: the memory available

// The error for memory that ran out while reading `file` (a std::bad_alloc
// the checks did not foresee): Error(TooLarge) naming the file, the size the
// last check on this thread let through (when there was one since
// forgetCheckedClaim) and the budget.
Error outOfMemoryError(const std::filesystem::path& file, const ReadOptions& options);
void forgetCheckedClaim();

// Multiplies the factors, throwing Error(TooLarge) naming `file` on overflow
// or when the product exceeds the budget of `options` (memoryLimit, else
// defaultMemoryLimit(), else the memory available). Every reader calls this
// before it allocates what a header claims.
std::size_t checkedByteCount(const std::filesystem::path& file,
                             std::initializer_list<std::size_t> factors,
                             const ReadOptions& options);

// The bytes of `count` items of `bytesEach` bytes (vertices a mesh header
// declares, say), checked the same way: Error(TooLarge) naming `file` and
// saying `what` they are on overflow or past `memoryLimit` (0: as
// checkedByteCount).
std::size_t checkedItemBytes(const std::filesystem::path& file, std::uint64_t count,
                             std::size_t bytesEach, std::string_view what, std::size_t memoryLimit);

// The bytes a streamed time series may keep in memory (ReadOptions::
// frameBudget) when its options give none: what was set here, else the
// environment's FLUXEL_FRAME_MEMORY ("512M", "2G"), else a quarter of the
// memory available (or of defaultMemoryLimit(), when smaller).
std::size_t defaultFrameBudget();
void setDefaultFrameBudget(std::size_t bytes);  // 0: back to the default

// "512M", "2G", "1.5GiB", "800k", "4096" (bytes): a size a user writes;
// nullopt when it is none.
std::optional<std::size_t> parseByteSize(std::string_view text);

// "1.5 GiB": a byte count for messages.
std::string humanBytes(double bytes);

// Throws Error(Truncated) naming `file` when it is shorter than `needed` bytes
// (for uncompressed data whose size is known before reading).
void requireFileSize(const std::filesystem::path& file, std::size_t needed);

}  // namespace fluxel

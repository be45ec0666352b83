#pragma once

#include <cstddef>
#include <filesystem>
#include <initializer_list>

#include "io/ReadOptions.h"

namespace fluxel {

// Bytes the system can give without swapping (MemAvailable on Linux).
std::size_t availableMemory();

// Multiplies the factors, throwing Error(TooLarge) naming `file` on overflow
// or when the product exceeds the budget of `options`. Every reader calls this
// before it allocates what a header claims.
std::size_t checkedByteCount(const std::filesystem::path& file,
                             std::initializer_list<std::size_t> factors,
                             const ReadOptions& options);

// Throws Error(Truncated) naming `file` when it is shorter than `needed` bytes
// (for uncompressed data whose size is known before reading).
void requireFileSize(const std::filesystem::path& file, std::size_t needed);

}  // namespace fluxel

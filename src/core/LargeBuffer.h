#pragma once

// Uninitialized byte buffers for data of many MiB (volumes and the
// renderers' copies of them). Buffers of 8 MiB or more are aligned to
// 2 MiB and asked for transparent huge pages: the first write into a
// fresh 4 KiB-paged buffer takes one page fault per 4 KiB, which costs
// more than reading the file that fills it (a 2.2 GB copy: 3.5 s of which
// most is faults, on a virtual machine).
//
// Even on huge pages, fresh memory is zeroed by the kernel as it is first
// touched: a time series played, or a part of a pyramid replaced by the
// next, allocates buffers of the sizes just freed, time point after time
// point. So large buffers freed are kept for a short while (kLargeKeep),
// within a reserve, and handed out again for a request of their size (or
// up to an eighth less): touched already, they cost no zeroing and no
// faults. A thread of their own frees them once they are older.
#include <chrono>
#include <cstddef>
#include <memory>

namespace fluxel {

using LargeBuffer = std::unique_ptr<std::byte[], void (*)(std::byte*)>;

// How long a freed large buffer waits to be taken again.
inline constexpr std::chrono::milliseconds kLargeKeep{2000};

// Not zeroed. Throws std::bad_alloc when the memory is not there.
LargeBuffer allocateLarge(std::size_t bytes);

// The most freed large buffers are kept for (0: none kept, and those kept
// are freed now). What is kept is resident beyond what a memory budget
// counts: setDefaultMemoryLimit (io/MemoryBudget) makes it an eighth of the
// limit, at most kLargeReserve.
inline constexpr std::size_t kLargeReserve = std::size_t{1} << 30;
void setLargeBufferReserve(std::size_t bytes);

struct LargeBufferStats {
  std::size_t keptBytes = 0;  // freed, waiting to be taken again
  std::size_t kept = 0;
  std::size_t reused = 0;  // allocations served from what was kept, ever
};
LargeBufferStats largeBufferStats();

}  // namespace fluxel

#pragma once

// Uninitialized byte buffers for data of many MiB (volumes and the
// renderers' copies of them). Buffers of 8 MiB or more are aligned to
// 2 MiB and asked for transparent huge pages: the first write into a
// fresh 4 KiB-paged buffer takes one page fault per 4 KiB, which costs
// more than reading the file that fills it (a 2.2 GB copy: 3.5 s of which
// most is faults, on a virtual machine).
#include <cstddef>
#include <memory>

namespace fluxel {

using LargeBuffer = std::unique_ptr<std::byte[], void (*)(std::byte*)>;

// Not zeroed. Throws std::bad_alloc when the memory is not there.
LargeBuffer allocateLarge(std::size_t bytes);

}  // namespace fluxel

#include "core/LargeBuffer.h"

#include <sys/mman.h>

#include <cstdlib>
#include <new>

namespace fluxel {

namespace {

constexpr std::size_t kHugePage = std::size_t{2} << 20;

void releaseNew(std::byte* p) {
  delete[] p;
}

void releaseAligned(std::byte* p) {
  std::free(p);
}

}  // namespace

LargeBuffer allocateLarge(std::size_t bytes) {
  if (bytes < 4 * kHugePage)
    return LargeBuffer(new std::byte[bytes], &releaseNew);
  const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
  void* p = std::aligned_alloc(kHugePage, rounded);
  if (!p)
    throw std::bad_alloc();
  ::madvise(p, rounded, MADV_HUGEPAGE);
  return LargeBuffer(static_cast<std::byte*>(p), &releaseAligned);
}

}  // namespace fluxel

// Large buffers freed are kept a short while within a reserve and handed
// out again for a request of their size: the same memory, no fresh pages.
#include <gtest/gtest.h>

#include <chrono>
#include <cstddef>
#include <cstring>
#include <thread>

#include "core/LargeBuffer.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

constexpr std::size_t MiB = std::size_t{1} << 20;

// A buffer of `bytes`, written (as its user would), and where it lies.
const std::byte* use(LargeBuffer& b, std::size_t bytes) {
  std::memset(b.get(), 1, bytes);
  return b.get();
}

TEST(LargeBuffer, AFreedBufferServesTheNextRequestOfItsSize) {
  setLargeBufferReserve(std::size_t{1} << 30);
  const std::size_t reused = largeBufferStats().reused;
  LargeBuffer a = allocateLarge(16 * MiB);
  const std::byte* at = use(a, 16 * MiB);
  a.reset();
  EXPECT_EQ(largeBufferStats().keptBytes, 16 * MiB);
  // Larger than an eighth more: fresh memory; the kept one stays.
  LargeBuffer big = allocateLarge(24 * MiB);
  EXPECT_NE(big.get(), at);
  EXPECT_EQ(largeBufferStats().reused, reused);
  // A request that rounds up (to 2 MiB) to its size: the same buffer.
  LargeBuffer again = allocateLarge(14 * MiB + 1);
  EXPECT_EQ(again.get(), at);
  EXPECT_EQ(largeBufferStats().reused, reused + 1);
  EXPECT_EQ(largeBufferStats().keptBytes, 0u);
  // Smaller buffers are plain allocations, never kept.
  LargeBuffer small = allocateLarge(MiB);
  use(small, MiB);
  small.reset();
  EXPECT_EQ(largeBufferStats().keptBytes, 0u);
  big.reset();
  again.reset();
  setLargeBufferReserve(0);
  EXPECT_EQ(largeBufferStats().keptBytes, 0u);
  EXPECT_EQ(largeBufferStats().kept, 0u);
}

TEST(LargeBuffer, WhatIsKeptStaysWithinTheReserveAndGoesWhenOld) {
  setLargeBufferReserve(40 * MiB);
  {
    LargeBuffer a = allocateLarge(16 * MiB), b = allocateLarge(16 * MiB),
                c = allocateLarge(16 * MiB);
    use(a, 16 * MiB);
    use(b, 16 * MiB);
    use(c, 16 * MiB);
  }
  // Three freed, two kept: the oldest went.
  EXPECT_EQ(largeBufferStats().keptBytes, 32 * MiB);
  // Larger than the whole reserve: freed at once.
  {
    LargeBuffer huge = allocateLarge(64 * MiB);
    use(huge, 64 * MiB);
  }
  EXPECT_EQ(largeBufferStats().keptBytes, 32 * MiB);
  // Nothing asks again: the reserve's thread frees them once kLargeKeep
  // has passed.
  const auto deadline = std::chrono::steady_clock::now() + kLargeKeep + std::chrono::seconds(20);
  while (largeBufferStats().kept > 0 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(largeBufferStats().kept, 0u);
  EXPECT_EQ(largeBufferStats().keptBytes, 0u);
  setLargeBufferReserve(std::size_t{1} << 30);
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

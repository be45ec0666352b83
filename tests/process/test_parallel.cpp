#include "core/Parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <vector>

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

TEST(ParallelFor, VisitsEveryIndexExactlyOnce) {
  for (unsigned threads : {1u, 2u, 8u, 0u}) {
    std::vector<std::atomic<int>> visits(1000);
    parallelFor(3, 1000, threads, [&](std::size_t i) { visits[i].fetch_add(1); });
    for (std::size_t i = 0; i < visits.size(); ++i) {
      ASSERT_EQ(visits[i].load(), i < 3 ? 0 : 1) << "index " << i << ", " << threads << " threads";
    }
  }
}

TEST(ParallelFor, EmptyRangeCallsNothing) {
  int calls = 0;
  parallelFor(5, 5, 4, [&](std::size_t) { ++calls; });
  parallelFor(6, 5, 4, [&](std::size_t) { ++calls; });
  EXPECT_EQ(calls, 0);
}

TEST(ParallelFor, RethrowsAnExceptionFromABody) {
  for (unsigned threads : {1u, 4u}) {
    std::atomic<int> calls{0};
    auto body = [&](std::size_t i) {
      calls.fetch_add(1);
      if (i == 37) {
        throw std::runtime_error("body failed");
      }
    };
    EXPECT_THROW(parallelFor(0, 10000, threads, body), std::runtime_error);
    // On one thread the first failure ends the loop at once.
    if (threads == 1) {
      EXPECT_EQ(calls.load(), 38);
    }
  }
}

TEST(ParallelFor, BlocksCoverTheRangeContiguously) {
  std::vector<std::atomic<int>> visits(100);
  std::atomic<int> blocks{0};
  parallelForBlocks(0, 100, 7, 3, [&](std::size_t lo, std::size_t hi) {
    EXPECT_LT(lo, hi);
    EXPECT_LE(hi - lo, 7u);
    blocks.fetch_add(1);
    for (std::size_t i = lo; i < hi; ++i) {
      visits[i].fetch_add(1);
    }
  });
  EXPECT_EQ(blocks.load(), 15);
  for (const auto& v : visits) {
    EXPECT_EQ(v.load(), 1);
  }
}

TEST(ParallelFor, ResolvesThreadCounts) {
  EXPECT_GE(resolveThreads(0, 1000), 1u);
  EXPECT_EQ(resolveThreads(8, 3), 3u);
  EXPECT_EQ(resolveThreads(4, 0), 1u);
  EXPECT_EQ(resolveThreads(2, 100), 2u);
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

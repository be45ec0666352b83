#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <system_error>
#include <thread>
#include <vector>

namespace fluxel {

// The number of threads to use for a request of `threads` (0 = one per
// hardware thread), never more than `work` items and never zero.
inline unsigned resolveThreads(unsigned threads, std::size_t work) {
  if (threads == 0) {
    threads = std::max(1u, std::thread::hardware_concurrency());
  }
  if (work < threads) {
    threads = static_cast<unsigned>(std::max<std::size_t>(work, 1));
  }
  return threads;
}

// Calls body(i) once for every i in [begin, end), on up to `threads` threads
// (0 = all hardware threads); the calling thread is one of them. Items are
// handed out one at a time from a shared counter, so uneven items (slices
// crossing many objects, slices crossing none) still balance. Which thread
// runs an item is unspecified: bodies must write disjoint outputs and derive
// any random numbers from the item, never from the thread. The first
// exception thrown by a body stops the hand-out and is rethrown here.
template <typename Body>
void parallelFor(std::size_t begin, std::size_t end, unsigned threads, Body&& body) {
  if (end <= begin) {
    return;
  }
  const unsigned count = resolveThreads(threads, end - begin);
  if (count == 1) {
    for (std::size_t i = begin; i < end; ++i) {
      body(i);
    }
    return;
  }

  std::atomic<std::size_t> next{begin};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex errorMutex;
  auto worker = [&] {
    for (;;) {
      if (failed.load(std::memory_order_relaxed)) {
        return;
      }
      const std::size_t i = next.fetch_add(1, std::memory_order_relaxed);
      if (i >= end) {
        return;
      }
      try {
        body(i);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(errorMutex);
        if (!error) {
          error = std::current_exception();
        }
        failed.store(true, std::memory_order_relaxed);
      }
    }
  };

  std::vector<std::thread> pool;
  pool.reserve(count - 1);
  for (unsigned t = 1; t < count; ++t) {
    // With fewer threads than asked the work still gets done, only slower.
    try {
      pool.emplace_back(worker);
    } catch (...) {  // std::system_error, or std::bad_alloc for the thread's state
      break;
    }
  }
  worker();
  for (std::thread& thread : pool) {
    thread.join();
  }
  if (error) {
    std::rethrow_exception(error);
  }
}

// Like parallelFor, but hands out contiguous blocks of at most `grain` items
// as body(blockBegin, blockEnd), for items too small to schedule one by one.
template <typename Body>
void parallelForBlocks(std::size_t begin, std::size_t end, std::size_t grain, unsigned threads,
                       Body&& body) {
  if (end <= begin) {
    return;
  }
  grain = std::max<std::size_t>(grain, 1);
  const std::size_t blocks = (end - begin + grain - 1) / grain;
  parallelFor(0, blocks, threads, [&](std::size_t b) {
    const std::size_t lo = begin + b * grain;
    body(lo, std::min(end, lo + grain));
  });
}

}  // namespace fluxel

#include "core/LargeBuffer.h"

#include <sys/mman.h>

#include <algorithm>
#include <condition_variable>
#include <cstdlib>
#include <deque>
#include <mutex>
#include <new>
#include <system_error>
#include <thread>
#include <unordered_map>
#include <vector>

namespace fluxel {

namespace {

constexpr std::size_t kHugePage = std::size_t{2} << 20;

using Clock = std::chrono::steady_clock;

// Every large buffer handed out (its rounded size) and those freed, kept
// oldest first. Never destroyed: a buffer may be freed during the
// destruction of other static objects.
struct Reserve {
  std::mutex mutex;
  std::condition_variable changed;
  std::unordered_map<const std::byte*, std::size_t> sizes;
  struct Kept {
    std::byte* bytes;
    std::size_t size;
    Clock::time_point freed;
  };
  std::deque<Kept> kept;
  std::size_t keptBytes = 0, limit = kLargeReserve, reused = 0;
  bool reaping = false;

  // Takes the buffers to free out of `kept` (older than kLargeKeep, or
  // beyond the limit, oldest first); called with the mutex held.
  void expire(Clock::time_point now, std::vector<std::byte*>& out) {
    while (!kept.empty() && (now - kept.front().freed >= kLargeKeep || keptBytes > limit)) {
      keptBytes -= kept.front().size;
      sizes.erase(kept.front().bytes);
      out.push_back(kept.front().bytes);
      kept.pop_front();
    }
  }

  // Frees what is kept once it is older than kLargeKeep.
  void reap() {
    std::unique_lock lock(mutex);
    for (;;) {
      if (kept.empty())
        changed.wait(lock);
      else
        changed.wait_until(lock, kept.front().freed + kLargeKeep);
      std::vector<std::byte*> free;
      expire(Clock::now(), free);
      lock.unlock();
      for (std::byte* p : free)
        std::free(p);
      lock.lock();
    }
  }
};

Reserve& reserve() {
  static Reserve* r = new Reserve;
  return *r;
}

void releaseNew(std::byte* p) {
  delete[] p;
}

void releaseHuge(std::byte* p) {
  Reserve& r = reserve();
  std::vector<std::byte*> free;
  {
    const std::lock_guard lock(r.mutex);
    const auto it = r.sizes.find(p);
    const std::size_t size = it == r.sizes.end() ? 0 : it->second;
    if (size == 0 || size > r.limit) {
      if (it != r.sizes.end())
        r.sizes.erase(it);
      free.push_back(p);
    } else {
      r.kept.push_back({p, size, Clock::now()});
      r.keptBytes += size;
      r.expire(Clock::now(), free);
      if (!r.reaping) {
        try {
          std::thread([&r] { r.reap(); }).detach();
          r.reaping = true;
        } catch (const std::system_error&) {
          // No thread: what is kept goes at the next allocation instead.
        }
      }
      r.changed.notify_one();
    }
  }
  for (std::byte* q : free)
    std::free(q);
}

}  // namespace

LargeBuffer allocateLarge(std::size_t bytes) {
  if (bytes < 4 * kHugePage)
    return LargeBuffer(new std::byte[bytes], &releaseNew);
  const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
  Reserve& r = reserve();
  std::vector<std::byte*> free;
  std::byte* taken = nullptr;
  {
    const std::lock_guard lock(r.mutex);
    r.expire(Clock::now(), free);
    // The smallest kept buffer that holds `rounded` and is at most an
    // eighth larger.
    auto best = r.kept.end();
    for (auto it = r.kept.begin(); it != r.kept.end(); ++it) {
      if (it->size >= rounded && it->size - rounded <= rounded / 8 &&
          (best == r.kept.end() || it->size < best->size))
        best = it;
    }
    if (best != r.kept.end()) {
      taken = best->bytes;
      r.keptBytes -= best->size;
      r.kept.erase(best);
      ++r.reused;
    }
  }
  for (std::byte* q : free)
    std::free(q);
  if (taken)
    return LargeBuffer(taken, &releaseHuge);
  void* p = std::aligned_alloc(kHugePage, rounded);
  if (!p)
    throw std::bad_alloc();
  ::madvise(p, rounded, MADV_HUGEPAGE);
  auto* bytesOut = static_cast<std::byte*>(p);
  {
    const std::lock_guard lock(r.mutex);
    r.sizes[bytesOut] = rounded;
  }
  return LargeBuffer(bytesOut, &releaseHuge);
}

void setLargeBufferReserve(std::size_t bytes) {
  Reserve& r = reserve();
  std::vector<std::byte*> free;
  {
    const std::lock_guard lock(r.mutex);
    r.limit = bytes;
    r.expire(Clock::now(), free);
  }
  for (std::byte* q : free)
    std::free(q);
}

LargeBufferStats largeBufferStats() {
  Reserve& r = reserve();
  const std::lock_guard lock(r.mutex);
  return {r.keptBytes, r.kept.size(), r.reused};
}

}  // namespace fluxel

#pragma once

#include <cstddef>
#include <memory>
#include <mutex>
#include <vector>

#include "core/Parallel.h"

namespace fluxel {

// Like parallelForBlocks, but each block also gets an accumulator (a
// histogram, a running minimum, a scratch buffer) that no other block uses at
// the same time: body(accumulator, blockBegin, blockEnd). Accumulators are
// made by make() when a block finds none free, so there are at most as many
// as threads; all of them are returned for the caller to merge. Blocks meet
// accumulators in no fixed order, so merged results must not depend on the
// order (sums, minima, maxima do not).
template <typename Make, typename Body>
auto parallelAccumulate(std::size_t begin, std::size_t end, std::size_t grain, unsigned threads,
                        Make&& make, Body&& body) {
  using Accumulator = decltype(make());
  std::vector<std::unique_ptr<Accumulator>> all;
  std::vector<Accumulator*> free;
  std::mutex mutex;
  parallelForBlocks(begin, end, grain, threads, [&](std::size_t lo, std::size_t hi) {
    Accumulator* acc = nullptr;
    {
      const std::lock_guard<std::mutex> lock(mutex);
      if (free.empty()) {
        all.push_back(std::make_unique<Accumulator>(make()));
        acc = all.back().get();
      } else {
        acc = free.back();
        free.pop_back();
      }
    }
    // Handed back even when the body throws, so a failure stays one failure.
    struct Release {
      std::mutex& m;
      std::vector<Accumulator*>& list;
      Accumulator* a;
      ~Release() {
        const std::lock_guard<std::mutex> lock(m);
        list.push_back(a);
      }
    } release{mutex, free, acc};
    body(*acc, lo, hi);
  });
  std::vector<Accumulator> result;
  result.reserve(all.size());
  for (auto& acc : all)
    result.push_back(std::move(*acc));
  return result;
}

}  // namespace fluxel

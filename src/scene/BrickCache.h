#pragma once

// Bricks of a pyramid in memory (core/BrickSource.h), read on loader
// threads in the order a view wants them, within a budget of bytes.
//
// The budget bounds the voxels of every brick alive: those the cache holds
// and those a caller still holds after the cache let them go. A brick is
// read only once its bytes are reserved; to make room, the cache lets go
// of bricks not wanted now (least recently used first), then of wanted ones
// less wanted than the one to read. A brick that still does not fit waits
// until the next wish list. A brick that cannot be read is kept as failed
// (its error, no voxels) and is not read again: a view shows a hole there
// and says why.
#include <condition_variable>
#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/BrickSource.h"

namespace fluxel {

struct Brick {
  BrickKey key;
  VoxelBox box;                   // the voxels it covers in its level
  std::vector<std::byte> voxels;  // x fastest; empty when it failed
  std::string error;              // why it could not be read
  bool failed() const { return !error.empty(); }
};

class BrickCache {
 public:
  // `loaders` threads read bricks (at least one).
  BrickCache(std::shared_ptr<const BrickSource> source, std::size_t budget, unsigned loaders = 2);
  ~BrickCache();
  BrickCache(const BrickCache&) = delete;
  BrickCache& operator=(const BrickCache&) = delete;

  const BrickSource& source() const { return *source_; }
  std::size_t budget() const;
  // A new budget; bricks past it are let go as room is needed.
  void setBudget(std::size_t bytes);

  // The brick when it has been read (or failed), else null. Counts as a use.
  std::shared_ptr<const Brick> find(const BrickKey& key);

  // The bricks wanted now, most wanted first; replaces the last list. The
  // loaders read those not yet read, in that order.
  void want(std::vector<BrickKey> keys);

  // Waits until every brick of the wish list is read or failed, or no more
  // fit in the budget. `progress` hears the fraction done; returning false
  // stops the wait (false is returned). True when nothing is left to read.
  bool waitForWanted(const std::function<bool(double)>& progress = {});

  // Called on a loader thread each time a brick has been read or failed
  // (a viewer repaints): it must not call back into the cache's wait.
  void setOnArrival(std::function<void()> callback);

  struct Stats {
    std::size_t budget = 0;
    std::size_t bytes = 0;      // voxels of the bricks alive (reserved included)
    std::size_t peakBytes = 0;  // the most `bytes` has been
    std::size_t resident = 0;   // bricks the cache holds
    std::size_t loaded = 0, evicted = 0, failed = 0;
    std::size_t pending = 0;  // wanted and not yet read (refused ones included)
    std::size_t refused = 0;  // wanted, but no room in the budget now
  };
  Stats stats() const;

 private:
  struct Accounts;  // bytes alive, shared with the bricks' deleters
  struct Entry {
    std::shared_ptr<const Brick> brick;
    std::uint64_t lastUse = 0;
  };

  void loaderLoop();
  // Under the lock: the index in the wish list of the next brick to read, or npos.
  std::size_t nextToRead();
  // Under the lock: lets go of bricks until `bytes` more fit, never of one
  // wanted at `rank` or before. True when they fit (and are reserved).
  bool reserve(std::size_t bytes, std::size_t rank);
  bool settled() const;  // under the lock: nothing left that can be read now

  std::shared_ptr<const BrickSource> source_;
  std::shared_ptr<Accounts> accounts_;
  mutable std::mutex mutex_;
  std::condition_variable work_, arrived_;
  std::map<BrickKey, Entry> entries_;
  std::vector<BrickKey> wanted_;
  std::map<BrickKey, std::size_t> rank_;  // of the wanted bricks
  std::map<BrickKey, bool> reading_;
  std::size_t refusedAt_ = static_cast<std::size_t>(-1);  // the wish list's first refused
  std::uint64_t clock_ = 0, generation_ = 0;
  std::size_t loaded_ = 0, evicted_ = 0, failed_ = 0;
  std::function<void()> onArrival_;
  bool stop_ = false;
  std::vector<std::thread> loaders_;
};

}  // namespace fluxel

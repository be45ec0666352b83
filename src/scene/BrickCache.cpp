#include "scene/BrickCache.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <limits>
#include <tuple>

#include "core/Error.h"
#include "core/ProcessInfo.h"

namespace fluxel {

namespace {
constexpr std::size_t kNone = static_cast<std::size_t>(-1);
}

struct BrickCache::Accounts {
  std::atomic<std::size_t> bytes{0}, peak{0};
  std::size_t budget = 0;  // under the cache's lock

  void add(std::size_t n) {
    const std::size_t now = bytes.fetch_add(n) + n;
    std::size_t seen = peak.load();
    while (now > seen && !peak.compare_exchange_weak(seen, now)) {
    }
  }
  void release(std::size_t n) { bytes.fetch_sub(n); }
};

BrickCache::BrickCache(std::shared_ptr<const BrickSource> source, std::size_t budget,
                       unsigned loaders)
    : source_(std::move(source)), accounts_(std::make_shared<Accounts>()) {
  if (!source_)
    throw Error(ErrorCode::InvalidArgument, "a brick cache needs a source");
  accounts_->budget = budget;
  for (unsigned i = 0; i < std::max(loaders, 1u); ++i)
    loaders_.emplace_back([this] { loaderLoop(); });
}

BrickCache::~BrickCache() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  work_.notify_all();
  for (std::thread& t : loaders_)
    t.join();
}

std::size_t BrickCache::budget() const {
  std::lock_guard lock(mutex_);
  return accounts_->budget;
}

void BrickCache::setBudget(std::size_t bytes) {
  {
    std::lock_guard lock(mutex_);
    accounts_->budget = bytes;
    refusedAt_ = kNone;
  }
  work_.notify_all();
}

std::shared_ptr<const Brick> BrickCache::find(const BrickKey& key) {
  std::lock_guard lock(mutex_);
  const auto it = entries_.find(key);
  if (it == entries_.end())
    return nullptr;
  it->second.lastUse = ++clock_;
  return it->second.brick;
}

void BrickCache::want(std::vector<BrickKey> keys) {
  {
    std::lock_guard lock(mutex_);
    wanted_ = std::move(keys);
    rank_.clear();
    for (std::size_t i = 0; i < wanted_.size(); ++i)
      rank_.emplace(wanted_[i], i);
    refusedAt_ = kNone;
    ++generation_;
  }
  work_.notify_all();
}

void BrickCache::setOnArrival(std::function<void()> callback) {
  std::lock_guard lock(mutex_);
  onArrival_ = std::move(callback);
}

std::size_t BrickCache::nextToRead() {
  for (std::size_t i = 0; i < wanted_.size(); ++i) {
    if (!entries_.count(wanted_[i]) && !reading_.count(wanted_[i]))
      return i;
  }
  return kNone;
}

bool BrickCache::reserve(std::size_t bytes, std::size_t rank) {
  const auto fits = [&] { return accounts_->bytes.load() + bytes <= accounts_->budget; };
  if (!fits()) {
    // Not wanted now, least recently used first; then wanted after `rank`,
    // the least wanted first. Failed bricks hold no voxels and stay.
    std::vector<std::tuple<int, std::uint64_t, BrickKey>> order;
    for (const auto& [key, entry] : entries_) {
      if (entry.brick->failed())
        continue;
      const auto r = rank_.find(key);
      if (r == rank_.end())
        order.emplace_back(0, entry.lastUse, key);
      else if (r->second > rank)
        order.emplace_back(1, std::numeric_limits<std::uint64_t>::max() - r->second, key);
    }
    std::sort(order.begin(), order.end());
    for (const auto& candidate : order) {
      entries_.erase(std::get<2>(candidate));  // frees its voxels unless a caller holds them
      ++evicted_;
      if (fits())
        break;
    }
  }
  if (!fits())
    return false;
  accounts_->add(bytes);
  return true;
}

void BrickCache::loaderLoop() {
  lowerThreadPriority();  // the views drawn come first
  std::unique_lock lock(mutex_);
  while (!stop_) {
    const std::size_t i = refusedAt_ == kNone ? nextToRead() : kNone;
    if (i == kNone) {
      work_.wait(lock);
      continue;
    }
    const BrickKey key = wanted_[i];
    const std::size_t bytes = source_->brickBytes(key);
    if (!reserve(bytes, i)) {
      refusedAt_ = i;
      arrived_.notify_all();
      continue;
    }
    reading_.emplace(key, true);
    lock.unlock();
    auto brick = std::make_unique<Brick>();
    brick->key = key;
    brick->box = source_->brickBox(key);
    try {
      brick->voxels = source_->readBrick(key);
      if (brick->voxels.size() != bytes)
        brick->error = source_->source() + ": " + describe(key) + " was read with " +
                       std::to_string(brick->voxels.size()) + " bytes, not " +
                       std::to_string(bytes);
    } catch (const std::exception& e) {
      brick->error = e.what();
    }
    const bool failed = brick->failed();
    if (failed) {
      brick->voxels = {};
      accounts_->release(bytes);
    }
    const std::size_t held = failed ? 0 : bytes;
    std::shared_ptr<const Brick> shared(brick.release(),
                                        [accounts = accounts_, held](const Brick* b) {
                                          delete b;
                                          accounts->release(held);
                                        });
    lock.lock();
    reading_.erase(key);
    entries_[key] = Entry{std::move(shared), ++clock_};
    ++(failed ? failed_ : loaded_);
    const std::function<void()> callback = onArrival_;
    arrived_.notify_all();
    if (callback) {
      lock.unlock();
      callback();
      lock.lock();
    }
  }
}

bool BrickCache::settled() const {
  if (!reading_.empty())
    return false;
  if (refusedAt_ != kNone)
    return true;
  for (const BrickKey& key : wanted_) {
    if (!entries_.count(key))
      return false;
  }
  return true;
}

bool BrickCache::waitForWanted(const std::function<bool(double)>& progress) {
  std::unique_lock lock(mutex_);
  for (;;) {
    std::size_t done = 0;
    for (const BrickKey& key : wanted_)
      done += entries_.count(key);
    if (progress && !progress(wanted_.empty() ? 1.0
                                              : static_cast<double>(done) /
                                                    static_cast<double>(wanted_.size())))
      return false;
    if (settled())
      return refusedAt_ == kNone;
    arrived_.wait_for(lock, std::chrono::milliseconds(50));
  }
}

BrickCache::Stats BrickCache::stats() const {
  std::lock_guard lock(mutex_);
  Stats s;
  s.budget = accounts_->budget;
  s.bytes = accounts_->bytes.load();
  s.peakBytes = accounts_->peak.load();
  s.resident = entries_.size();
  s.loaded = loaded_;
  s.evicted = evicted_;
  s.failed = failed_;
  for (const BrickKey& key : wanted_)
    s.pending += entries_.count(key) ? 0 : 1;
  if (refusedAt_ != kNone)
    s.refused = s.pending;
  return s;
}

}  // namespace fluxel

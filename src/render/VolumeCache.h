#pragma once

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <map>
#include <memory>
#include <utility>
#include <vector>

#include "core/Volume.h"

namespace fluxel {

// A renderer's copies of volumes (GL textures, the CPU ray caster's
// interleaved voxels), by the volumes' ids: rebuilt when a volume changes
// (its version) or another volume takes an id's place, and dropped when not
// drawn for a while (closed datasets, discarded filter results): for a
// number of frames and a time both, so that a renderer shared by several
// views (whose frames interleave) keeps what each of them shows. A copy of
// a volume that has been freed (a time point a streamed series let go) is
// dropped at the next evict(), and one of a short-lived volume (a time point
// of a streamed series) once not drawn for two frames: a series played
// through would otherwise hold a copy of every time point it keeps. `Copy` has
// volumes(), the volumes it was made from.
template <typename Copy>
class VolumeCache {
 public:
  // The copy of `volumes`, made by make() when missing or stale; `frame`
  // counts the renderer's frames.
  template <typename Make>
  Copy& get(const std::vector<const Volume*>& volumes, std::uint64_t frame, Make&& make) {
    return get(volumes, frame, std::forward<Make>(make), [](const Copy&) { return true; });
  }
  // The same, made again also where keep(copy) says a copy no longer serves.
  template <typename Make, typename Keep>
  Copy& get(const std::vector<const Volume*>& volumes, std::uint64_t frame, Make&& make,
            Keep&& keep) {
    std::vector<std::uint64_t> ids, versions;
    std::vector<std::weak_ptr<const void>> lives;
    bool shortLived = false;
    for (const Volume* v : volumes) {
      shortLived = shortLived || v->shortLived();
      ids.push_back(v->id());
      versions.push_back(v->version());
      if (!v->empty())
        lives.push_back(v->lifetime());
    }
    Entry& entry = entries_[ids];
    if (!entry.copy || entry.versions != versions || entry.copy->volumes() != volumes ||
        !keep(*entry.copy)) {
      entry.copy.reset();  // free the old copy before making the new one
      entry.copy = make();
      entry.versions = versions;
      entry.lives = std::move(lives);
    }
    entry.shortLived = shortLived;
    entry.lastFrame = frame;
    entry.lastUse = Clock::now();
    return *entry.copy;
  }

  // Drops the copies drawn neither in the last `age` frames nor in the last
  // `keep` of time, and those of freed volumes.
  void evict(std::uint64_t frame, std::uint64_t age = 16,
             std::chrono::milliseconds keep = std::chrono::seconds(30)) {
    const auto now = Clock::now();
    for (auto it = entries_.begin(); it != entries_.end();) {
      const bool freed = std::any_of(it->second.lives.begin(), it->second.lives.end(),
                                     [](const auto& life) { return life.expired(); });
      const std::uint64_t unused = frame - it->second.lastFrame;
      const bool old = freed || (it->second.shortLived && unused > 2) ||
                       (unused > age && now - it->second.lastUse > keep);
      it = old ? entries_.erase(it) : std::next(it);
    }
  }

  // Makes room for a copy of `volumes` taking `bytes` within `budget` bytes
  // (Copy::bytes() of those kept): drops the copies of other volumes, least
  // recently drawn first, but none drawn in frame `frame` (the other
  // textures of the same picture). What is left may still exceed the budget.
  void makeRoom(const std::vector<const Volume*>& volumes, std::size_t bytes, std::size_t budget,
                std::uint64_t frame) {
    std::vector<std::uint64_t> ids;
    for (const Volume* v : volumes)
      ids.push_back(v->id());
    std::size_t held = 0;
    std::vector<typename decltype(entries_)::iterator> others;
    for (auto it = entries_.begin(); it != entries_.end(); ++it) {
      if (it->first == ids || !it->second.copy)
        continue;
      held += it->second.copy->bytes();
      if (it->second.lastFrame != frame)
        others.push_back(it);
    }
    std::sort(others.begin(), others.end(),
              [](auto a, auto b) { return a->second.lastUse < b->second.lastUse; });
    for (auto it : others) {
      if (held + bytes <= budget)
        break;
      held -= it->second.copy->bytes();
      entries_.erase(it);
    }
  }

  // Copy::bytes() of every copy held.
  std::size_t bytes() const {
    std::size_t sum = 0;
    for (const auto& [ids, entry] : entries_)
      sum += entry.copy ? entry.copy->bytes() : 0;
    return sum;
  }

  std::size_t size() const { return entries_.size(); }
  void clear() { entries_.clear(); }

 private:
  using Clock = std::chrono::steady_clock;
  struct Entry {
    std::unique_ptr<Copy> copy;
    std::vector<std::uint64_t> versions;
    std::vector<std::weak_ptr<const void>> lives;
    bool shortLived = false;
    std::uint64_t lastFrame = 0;
    Clock::time_point lastUse;
  };
  std::map<std::vector<std::uint64_t>, Entry> entries_;
};

}  // namespace fluxel

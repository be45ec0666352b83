#pragma once

#include <cstdint>
#include <iterator>
#include <map>
#include <memory>
#include <vector>

#include "core/Volume.h"

namespace fluxel {

// A renderer's copies of volumes (GL textures, the CPU ray caster's
// interleaved voxels), by the volumes' ids: rebuilt when a volume changes
// (its version) or another volume takes an id's place, and dropped when not
// drawn for a while (closed datasets, discarded filter results). `Copy`
// has volumes(), the volumes it was made from.
template <typename Copy>
class VolumeCache {
 public:
  // The copy of `volumes`, made by make() when missing or stale; `frame`
  // counts the renderer's frames.
  template <typename Make>
  Copy& get(const std::vector<const Volume*>& volumes, std::uint64_t frame, Make&& make) {
    std::vector<std::uint64_t> ids, versions;
    for (const Volume* v : volumes) {
      ids.push_back(v->id());
      versions.push_back(v->version());
    }
    Entry& entry = entries_[ids];
    if (!entry.copy || entry.versions != versions || entry.copy->volumes() != volumes) {
      entry.copy.reset();  // free the old copy before making the new one
      entry.copy = make();
      entry.versions = versions;
    }
    entry.lastFrame = frame;
    return *entry.copy;
  }

  // Drops the copies not drawn in the last `age` frames.
  void evict(std::uint64_t frame, std::uint64_t age = 16) {
    for (auto it = entries_.begin(); it != entries_.end();)
      it = frame - it->second.lastFrame > age ? entries_.erase(it) : std::next(it);
  }

  void clear() { entries_.clear(); }

 private:
  struct Entry {
    std::unique_ptr<Copy> copy;
    std::vector<std::uint64_t> versions;
    std::uint64_t lastFrame = 0;
  };
  std::map<std::vector<std::uint64_t>, Entry> entries_;
};

}  // namespace fluxel

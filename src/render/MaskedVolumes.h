#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <utility>

#include "core/Volume.h"
#include "render/FrameRequest.h"

namespace fluxel {

// The masked channels of a request (RenderChannel::keep) as every renderer
// draws them: from a copy of the channel's voxels with those outside the
// mask set to 0. Drawing that copy is what makes culling exact: trilinear
// samples, central-difference gradients and empty-space skipping all see
// the culled voxels as 0, in the GL ray caster, the CPU ray caster and the
// reference alike. Each (volume, mask) pair keeps one copy, rewritten in
// place (and marked modified) when either changes, so that the renderers'
// own caches of it are refreshed rather than multiplied while a mask is
// re-made; copies not drawn by the last 16 frames for 30 s are dropped.
class MaskedVolumes {
 public:
  // The request with each masked channel's volume replaced by its copy and
  // its mask cleared. Throws Error(InvalidArgument) for a mask that is not
  // an 8-bit volume of the channel's extent, Error(TooLarge) when the copy
  // cannot be allocated.
  FrameRequest substitute(const FrameRequest& request);

  std::size_t size() const { return entries_.size(); }

 private:
  using Clock = std::chrono::steady_clock;
  struct Entry {
    std::unique_ptr<Volume> copy;
    std::uint64_t volumeVersion = 0, keepVersion = 0;
    std::uint64_t lastFrame = 0;
    Clock::time_point lastUse;
  };
  std::map<std::pair<std::uint64_t, std::uint64_t>, Entry> entries_;
  std::uint64_t frame_ = 0;
};

// `volume` with its voxels where `keep` is 0 set to 0, written into `out`
// (allocated when it is empty or of another shape).
void maskVolume(const Volume& volume, const Volume& keep, Volume& out);

}  // namespace fluxel

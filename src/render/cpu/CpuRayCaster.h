#pragma once

#include <cstdint>
#include <memory>

#include "render/FrameRequest.h"

namespace fluxel {

struct CpuRayCasterOptions {
  unsigned threads = 0;  // 0: every hardware thread
  bool emptySpaceSkipping = true;
  // Previews (FrameRequest::sampleRateScale at 1/2 or less) read the
  // volumes at half resolution.
  bool halfResolutionPreviews = true;
};

// The ray caster for machines without a GPU: the GL renderer's marches and
// blending done on the CPU, built for speed rather than as an oracle (that
// is CpuRenderer). One march reads up to four channels with one load per
// voxel from an interleaved copy of the data, and computes the transfer
// function, gradients and shading of those channels together in SIMD
// lanes; gradients come from the 32 voxels around a sample only where a
// shaded or boundary channel is visible; empty blocks are skipped; tiles
// of the frame are spread over the threads. The picture is the GL
// renderer's within the render tolerance (docs/rendering.md).
class CpuRayCaster final : public Renderer {
 public:
  explicit CpuRayCaster(CpuRayCasterOptions options = {});
  ~CpuRayCaster() override;

  // Drops the copies of volumes that are no longer drawn.
  void clearCache();

  // What the last frame did: rays cast (per march and part between mesh
  // surfaces), samples interpolated, and of those the shaded ones.
  struct Stats {
    std::uint64_t rays = 0, samples = 0, shaded = 0;
  };
  Stats lastFrameStats() const;

 protected:
  Image draw(const FrameRequest& request) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fluxel

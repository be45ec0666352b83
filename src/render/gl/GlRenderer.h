#pragma once

#include <cstddef>
#include <memory>

#include "render/FrameRequest.h"

namespace fluxel {

// The GPU memory budget new GL renderers take (--gpu-memory, the viewer's
// GPU memory setting): 3 GiB unless set; 0 sets it back.
std::size_t defaultGpuBudget();
void setDefaultGpuBudget(std::size_t bytes);

struct GlRendererOptions {
  // Longest brick edge in voxels; 0 = the driver's GL_MAX_3D_TEXTURE_SIZE.
  std::size_t maxBrickEdge = 0;
  // Bytes of volume textures kept on the GPU between frames: those of the
  // volumes drawn longest ago go to make room for others; a picture whose
  // textures exceed it uploads its bricks as they are drawn and frees them
  // after.
  std::size_t gpuBudgetBytes = defaultGpuBudget();
  bool emptySpaceSkipping = true;
};

// The OpenGL 4.5 ray caster: a compute shader per pass, bricks composited
// front to back, empty-space skipping from per-block value ranges. It draws
// with whatever context is current; headless callers make a GlContext first.
class GlRenderer final : public Renderer {
 public:
  explicit GlRenderer(GlRendererOptions options = {});
  ~GlRenderer() override;

  // Drops the textures of volumes that are no longer drawn.
  void clearCache();
  // Bytes of volume textures kept between frames.
  std::size_t residentBytes() const;
  // A new budget (GlRendererOptions::gpuBudgetBytes), from the next frame.
  void setGpuBudget(std::size_t bytes);

 protected:
  Image draw(const FrameRequest& request) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fluxel

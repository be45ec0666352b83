#pragma once

#include <cstddef>
#include <memory>

#include "render/FrameRequest.h"

namespace fluxel {

struct GlRendererOptions {
  // Longest brick edge in voxels; 0 = the driver's GL_MAX_3D_TEXTURE_SIZE.
  std::size_t maxBrickEdge = 0;
  // Bytes of volume textures kept on the GPU between frames; past it, bricks
  // are uploaded as they are drawn and freed after.
  std::size_t gpuBudgetBytes = std::size_t{3} << 30;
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

 protected:
  Image draw(const FrameRequest& request) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fluxel

#pragma once

#include "render/FrameRequest.h"

namespace fluxel {

// The reference renderer: the ray casting of the GL renderer done plainly on
// the CPU (no empty-space skipping, no bricks), from the same shared math.
// It is the oracle of the tests, meant for small volumes.
class CpuRenderer final : public Renderer {
 public:
  explicit CpuRenderer(unsigned threads = 0) : threads_(threads) {}

 protected:
  Image draw(const FrameRequest& request) override;

 private:
  unsigned threads_;
};

}  // namespace fluxel

#pragma once

#include <cstddef>
#include <vector>

#include "render/FrameRequest.h"
#include "render/shared/ShaderMath.h"

namespace fluxel {

// How the channels of a view become ray-casting passes and how the passes'
// images combine. Both renderers follow the same plan.
enum class PassBlend {
  Over,  // the pass covers what is below it (layered mode)
  Add,   // the pass is added (composite mode, MIP passes)
};

struct RenderPass {
  std::vector<std::size_t> channels;  // mixed per sample along each ray
  bool mip = false;                   // a single channel, maximum projection
  float sampleRate = 1.0f;            // samples per finest voxel
  PassBlend blend = PassBlend::Over;
};

// Passes in the order they are combined: the first is at the bottom.
std::vector<RenderPass> planPasses(const FrameRequest& request);

// The shared transfer-function parameters of one channel.
shader::ChannelTf channelTf(const ChannelSettings& s);

// Normalized intensity = stored value × scale + bias, where the stored value
// is what a texture returns (unsigned integers normalized to [0, 1]).
struct ValueMap {
  float scale = 1.0f, bias = 0.0f;
};
ValueMap valueMap(const Volume& volume, const ChannelSettings& s);

// The final picture: premultiplied colour over the background, 8 bits.
Image finishFrame(const std::vector<glm::vec4>& accum, std::size_t width, std::size_t height,
                  glm::vec3 background);

}  // namespace fluxel

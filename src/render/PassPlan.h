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

// Channels read together by one march: one texture's components in GL, one
// interleaved voxel on the CPU ray caster.
constexpr std::size_t kChannelsPerMarch = 4;

// One march of up to four channels that share a texture and a sample rate,
// writing `slotCount` layers of the slot image from `slotBase`.
struct March {
  std::size_t texture = 0;  // channel index / kChannelsPerMarch
  float sampleRate = 1.0f;
  std::vector<std::size_t> channels;  // request channel indices
  std::vector<int> slotOf;            // per channel
  int slotCount = 0;
  int mixedSlot = -1;
  std::size_t slotBase = 0;
};

// A slot's place in the plan: how it combines into the frame.
struct SlotBlend {
  std::size_t march = 0;
  int slot = 0;
  std::size_t channel = 0;  // its (first) channel: the MIP transfer function
  bool mip = false;
  bool add = false;
};

// The marches that draw a plan, and the order their slots blend in. Each
// pass of the plan becomes one slot; a mixed pass spanning several textures
// becomes one slot per texture, added together.
void planMarches(const FrameRequest& request, const std::vector<RenderPass>& passes,
                 std::vector<March>& marches, std::vector<SlotBlend>& blends);

// Bit s: slot s of march `march` (an index into the marches) holds a MIP.
unsigned marchMipSlots(const std::vector<SlotBlend>& blends, std::size_t march);

// Per slot s of march `march`, bit u set when slot u is laid over it
// (blended over, not added, later in the order): s is hidden once u is
// opaque.
std::vector<unsigned> slotHiders(const std::vector<SlotBlend>& blends, std::size_t march,
                                 int slotCount);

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

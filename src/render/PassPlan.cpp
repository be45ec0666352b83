#include "render/PassPlan.h"

#include <algorithm>

namespace fluxel {

std::vector<RenderPass> planPasses(const FrameRequest& request) {
  const std::size_t n = request.channels.size();
  auto visible = [&](std::size_t c) { return request.channels[c].settings.visible; };
  auto mip = [&](std::size_t c) { return request.channels[c].settings.mip; };
  auto rate = [&](std::size_t c) {
    return std::max(request.channels[c].settings.sampleRate * request.sampleRateScale, 0.01f);
  };
  auto single = [&](std::size_t c, PassBlend blend) {
    return RenderPass{{c}, mip(c), rate(c), blend};
  };
  // The non-MIP channels of `take` mixed per sample in one pass, then each
  // MIP channel of `take` in a pass of its own (a maximum cannot mix along
  // a ray).
  std::vector<RenderPass> passes;
  auto addPasses = [&](auto take, PassBlend mixedBlend, PassBlend mipBlend) {
    RenderPass mixed;
    mixed.blend = mixedBlend;
    mixed.sampleRate = 0.0f;
    for (std::size_t c = 0; c < n; ++c) {
      if (!visible(c) || mip(c) || !take(c))
        continue;
      mixed.channels.push_back(c);
      mixed.sampleRate = std::max(mixed.sampleRate, rate(c));
    }
    if (!mixed.channels.empty())
      passes.push_back(mixed);
    for (std::size_t c = 0; c < n; ++c) {
      if (visible(c) && mip(c) && take(c))
        passes.push_back(single(c, mipBlend));
    }
  };
  // The parts of one view channel (its regions) draw together: a layered or
  // composite pass is a layer's, not a part's.
  std::size_t layers = 0;
  for (std::size_t c = 0; c < n; ++c)
    layers = std::max(layers, channelLayer(request, c) + 1);
  auto ofLayer = [&](std::size_t layer) {
    return [&request, layer](std::size_t c) { return channelLayer(request, c) == layer; };
  };
  switch (request.view.mode) {
    case RenderMode::DepthSorted:
      addPasses([](std::size_t) { return true; }, PassBlend::Over, PassBlend::Add);
      break;
    case RenderMode::Layered:
      for (std::size_t layer : layerStack(request.view.layerOrder, layers))
        addPasses(ofLayer(layer), PassBlend::Over, PassBlend::Over);
      break;
    case RenderMode::Composite:
      for (std::size_t layer = 0; layer < layers; ++layer)
        addPasses(ofLayer(layer), PassBlend::Add, PassBlend::Add);
      break;
  }
  return passes;
}

void planMarches(const FrameRequest& request, const std::vector<RenderPass>& passes,
                 std::vector<March>& marches, std::vector<SlotBlend>& blends) {
  // A march mixes the channels of one pass at most (its mixed slot): the
  // pass that owns each march's mixed slot, -1 for none.
  std::vector<std::ptrdiff_t> mixedPass;
  auto marchFor = [&](std::size_t channel, float rate, std::ptrdiff_t mixing) -> std::size_t {
    const std::size_t texture = channel / kChannelsPerMarch;
    for (std::size_t i = 0; i < marches.size(); ++i) {
      if (marches[i].texture == texture && marches[i].sampleRate == rate &&
          (mixing < 0 || mixedPass[i] < 0 || mixedPass[i] == mixing))
        return i;
    }
    marches.push_back(March{texture, rate, {}, {}, 0, -1, 0});
    mixedPass.push_back(-1);
    return marches.size() - 1;
  };
  for (std::size_t p = 0; p < passes.size(); ++p) {
    const RenderPass& pass = passes[p];
    // Depth mode mixes its pass of every channel; the other modes mix the
    // parts of a channel with regions.
    const bool mixed =
        !pass.mip && (request.view.mode == RenderMode::DepthSorted || pass.channels.size() > 1);
    const std::ptrdiff_t mixing = mixed ? static_cast<std::ptrdiff_t>(p) : -1;
    std::vector<std::size_t> used;  // marches this pass has a slot in
    for (std::size_t c : pass.channels) {
      const std::size_t mi = marchFor(c, pass.sampleRate, mixing);
      if (mixed)
        mixedPass[mi] = mixing;
      March& m = marches[mi];
      int slot = -1;
      if (mixed && m.mixedSlot >= 0) {
        slot = m.mixedSlot;
      } else {
        slot = m.slotCount++;
        if (mixed)
          m.mixedSlot = slot;
        blends.push_back(
            SlotBlend{mi, slot, c, pass.mip, pass.blend == PassBlend::Add || !used.empty()});
        used.push_back(mi);
      }
      m.channels.push_back(c);
      m.slotOf.push_back(slot);
    }
  }
  std::size_t base = 0;
  for (March& m : marches) {
    m.slotBase = base;
    base += static_cast<std::size_t>(m.slotCount);
  }
}

unsigned marchMipSlots(const std::vector<SlotBlend>& blends, std::size_t march) {
  unsigned mip = 0;
  for (const SlotBlend& b : blends) {
    if (b.mip && b.march == march)
      mip |= 1u << b.slot;
  }
  return mip;
}

std::vector<unsigned> slotHiders(const std::vector<SlotBlend>& blends, std::size_t march,
                                 int slotCount) {
  // A slot blended over (not added to) what lies below, later in the blend
  // order, hides every earlier slot.
  std::vector<unsigned> hiders(static_cast<std::size_t>(slotCount), 0);
  for (std::size_t i = 0; i < blends.size(); ++i) {
    if (blends[i].march != march || blends[i].mip || blends[i].add)
      continue;
    for (std::size_t j = 0; j < i; ++j) {
      if (blends[j].march == march)
        hiders[static_cast<std::size_t>(blends[j].slot)] |= 1u << blends[i].slot;
    }
  }
  return hiders;
}

shader::ChannelTf channelTf(const ChannelSettings& s) {
  shader::ChannelTf tf{};
  tf.color = s.color * s.luminance;
  tf.alpha = s.alpha;
  tf.gammaInv = 1.0f / std::max(s.gamma, 1e-3f);
  tf.low = s.low;
  tf.high = s.high;
  tf.offset = std::clamp(s.offset, s.low, s.high);
  tf.boundary = s.boundary;
  tf.ambient = s.ambient;
  tf.diffuse = s.diffuse;
  tf.specular = s.specular;
  tf.shininess = s.shininess;
  tf.shading = s.shading ? 1 : 0;
  return tf;
}

ValueMap valueMap(const Volume& volume, const ChannelSettings& s) {
  float stored = 1.0f;  // voxel units per texture unit
  if (volume.type() == VoxelType::UInt8)
    stored = 255.0f;
  if (volume.type() == VoxelType::UInt16)
    stored = 65535.0f;
  const float width = s.rangeMax - s.rangeMin;
  return {stored / width, -s.rangeMin / width};
}

Image finishFrame(const std::vector<glm::vec4>& accum, std::size_t width, std::size_t height,
                  glm::vec3 background) {
  Image image(width, height);
  for (std::size_t i = 0; i < width * height; ++i) {
    const glm::vec4 a = accum[i];
    const glm::vec3 c =
        glm::clamp(glm::vec3(a) + (1.0f - std::min(a.a, 1.0f)) * background, 0.0f, 1.0f);
    for (int k = 0; k < 3; ++k) {
      image.rgba[i * 4 + k] = static_cast<std::uint8_t>(c[k] * 255.0f + 0.5f);
    }
    image.rgba[i * 4 + 3] = 255;
  }
  return image;
}

}  // namespace fluxel

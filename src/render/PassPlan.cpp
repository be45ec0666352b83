#include "render/PassPlan.h"

#include <algorithm>

namespace fluxel {

std::vector<RenderPass> planPasses(const FrameRequest& request) {
  const std::size_t n = request.channels.size();
  auto visible = [&](std::size_t c) { return request.channels[c].settings.visible; };
  auto rate = [&](std::size_t c) {
    return std::max(request.channels[c].settings.sampleRate * request.sampleRateScale, 0.01f);
  };
  auto single = [&](std::size_t c, PassBlend blend) {
    return RenderPass{{c}, request.channels[c].settings.mip, rate(c), blend};
  };
  std::vector<RenderPass> passes;
  switch (request.view.mode) {
    case RenderMode::DepthSorted: {
      // Non-MIP channels mix per sample; MIP channels cannot mix along a ray
      // and are added on top as their own passes.
      RenderPass mixed;
      mixed.blend = PassBlend::Over;
      mixed.sampleRate = 0.0f;
      for (std::size_t c = 0; c < n; ++c) {
        if (!visible(c) || request.channels[c].settings.mip)
          continue;
        mixed.channels.push_back(c);
        mixed.sampleRate = std::max(mixed.sampleRate, rate(c));
      }
      if (!mixed.channels.empty())
        passes.push_back(mixed);
      for (std::size_t c = 0; c < n; ++c) {
        if (visible(c) && request.channels[c].settings.mip)
          passes.push_back(single(c, PassBlend::Add));
      }
      break;
    }
    case RenderMode::Layered: {
      for (std::size_t c : layerStack(request.view.layerOrder, n)) {
        if (visible(c))
          passes.push_back(single(c, PassBlend::Over));
      }
      break;
    }
    case RenderMode::Composite:
      for (std::size_t c = 0; c < n; ++c) {
        if (visible(c))
          passes.push_back(single(c, PassBlend::Add));
      }
      break;
  }
  return passes;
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

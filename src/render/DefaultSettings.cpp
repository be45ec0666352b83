#include "render/DefaultSettings.h"

#include <algorithm>
#include <cmath>

#include "process/AutoLevels.h"

namespace fluxel {

namespace {

// Fraction of voxels above `level`, from every 7th voxel (plenty for a
// default; the stride is prime so it does not alias with row lengths).
double foregroundFraction(const Volume& v, double level) {
  return visitVoxelType(v.type(), [&](auto tag) {
    using T = decltype(tag);
    const auto voxels = v.voxels<T>();
    std::size_t above = 0, seen = 0;
    for (std::size_t i = 0; i < voxels.size(); i += 7, ++seen) {
      if (static_cast<double>(voxels[i]) > level)
        ++above;
    }
    return seen ? static_cast<double>(above) / static_cast<double>(seen) : 0.0;
  });
}

}  // namespace

glm::vec3 defaultChannelColor(std::size_t index, std::size_t count) {
  if (count == 1)
    return {1, 1, 1};
  static const glm::vec3 fiji[] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1},
                                   {0, 1, 1}, {1, 0, 1}, {1, 1, 0}};
  return fiji[index % 7];
}

ChannelSettings defaultChannelSettings(const Dataset& dataset, std::size_t channel,
                                       std::size_t frame) {
  ChannelSettings s;
  const ChannelInfo& info = dataset.channels().at(channel);
  s.color = info.color.value_or(defaultChannelColor(channel, dataset.channelCount()));
  // A colour LUT of black or near black would hide the channel.
  if (std::max({s.color.r, s.color.g, s.color.b}) < 0.2f) {
    s.color = defaultChannelColor(channel, dataset.channelCount());
  }
  const AutoLevels levels = autoLevels(dataset.volume(channel, frame));
  s.rangeMin = static_cast<float>(levels.low);
  s.rangeMax = static_cast<float>(std::max(levels.high, levels.low + 1e-6));
  // The noise floor maps to 0: start the tent just above it and ramp up to
  // the brightest structures.
  s.low = 0.05f;
  s.high = 1.0f;
  s.offset = 1.0f;
  // Opacity by how much of the volume the channel fills: sparse labels
  // (fibres, a few cells) opaque enough to see, dense ones (all nuclei)
  // transparent enough not to hide them.
  const double filled = foregroundFraction(dataset.volume(channel, frame), levels.low);
  const double t = std::clamp((std::log10(std::max(filled, 1e-6)) + 2.5) / 1.5, 0.0, 1.0);
  s.alpha = static_cast<float>(0.8 - 0.77 * t);  // ≤0.3 % filled: 0.8; ≥10 %: 0.03
  // Thin structures are seen through few samples, each dimmed by the ramp
  // in both colour and opacity: give sparse channels more light.
  s.luminance = static_cast<float>(1.0 + 1.5 * (1.0 - t));
  return s;
}

std::vector<ChannelSettings> defaultChannelSettings(const Dataset& dataset, std::size_t frame) {
  std::vector<ChannelSettings> all;
  for (std::size_t c = 0; c < dataset.channelCount(); ++c) {
    all.push_back(defaultChannelSettings(dataset, c, frame));
  }
  return all;
}

}  // namespace fluxel

#include "render/DefaultSettings.h"

#include <algorithm>

#include "process/AutoLevels.h"

namespace fluxel {

glm::vec3 defaultChannelColor(std::size_t index, std::size_t count) {
  if (count == 1) return {1, 1, 1};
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
  // the brightest structures, with enough transparency to see inside.
  s.low = 0.05f;
  s.high = 1.0f;
  s.offset = 1.0f;
  s.alpha = dataset.channelCount() > 1 ? 0.5f : 0.7f;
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

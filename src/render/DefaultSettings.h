#pragma once

#include <cstddef>
#include <vector>

#include <glm/vec3.hpp>

#include "core/Dataset.h"
#include "core/RenderSettings.h"

namespace fluxel {

// The colour Fiji gives channel `index` of `count` in a composite: one
// channel grey, then red, green, blue, grey, cyan, magenta, yellow.
glm::vec3 defaultChannelColor(std::size_t index, std::size_t count);

// Settings a channel starts from: the file's colour (else Fiji's), a display
// range from the channel's auto levels (noise floor below, brightest
// structures near the top), and a ramp transfer function that shows them.
ChannelSettings defaultChannelSettings(const Dataset& dataset, std::size_t channel,
                                       std::size_t frame = 0);

std::vector<ChannelSettings> defaultChannelSettings(const Dataset& dataset, std::size_t frame = 0);

}  // namespace fluxel

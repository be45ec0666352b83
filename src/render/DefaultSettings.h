#pragma once

#include <cstddef>
#include <vector>

#include <glm/vec3.hpp>

#include "core/Dataset.h"
#include "core/RenderSettings.h"
#include "process/AutoLevels.h"

namespace fluxel {

// The colour Fiji gives channel `index` of `count` in a composite: one
// channel grey, then red, green, blue, grey, cyan, magenta, yellow.
glm::vec3 defaultChannelColor(std::size_t index, std::size_t count);

// Settings a channel starts from: the file's colour (else Fiji's), a display
// range from the channel's auto levels (noise floor below, brightest
// structures near the top), and a ramp transfer function that shows them.
// A time series gets one range for all its time points (seriesLevels).
// The second form does all channels at once (sampling the series once).
ChannelSettings defaultChannelSettings(const Dataset& dataset, std::size_t channel,
                                       std::size_t frame = 0);
std::vector<ChannelSettings> allChannelDefaults(const Dataset& dataset, std::size_t frame = 0);
// The same from auto levels already measured (seriesLevels).
std::vector<ChannelSettings> allChannelDefaults(const Dataset& dataset,
                                                const std::vector<AutoLevels>& levels,
                                                std::size_t frame = 0);

// Each channel's auto levels over a time series: from up to five time
// points spread over it (the first and last among them), the median of
// their lows and the largest of their highs, so that brightness holds from
// one time point to the next and the brightest is not clipped. One time
// point: its own levels. Time point `frame` must be resident; the samples
// of a streamed series are read for the moment.
std::vector<AutoLevels> seriesLevels(const Dataset& dataset, std::size_t frame = 0);

// Auto exposure: brightens each channel (its luminance, never down) so that
// its brightest pixels in a small preview of the default view reach a
// comfortable level, as a camera meters a scene. Thin or dim structures
// otherwise come out nearly black: colour and opacity both follow the
// transfer function, so a faint voxel is dimmed twice. Uses the CPU
// reference renderer on a 48 × 48 preview; channels that show nothing (or
// only a few pixels of it) are left alone.
// The zoom that frames what the channels show: the volume's half-diagonal
// over that of the foreground's box (the 0.5th to 99.5th percentile of the
// coordinates of voxels above each channel's `low`), measured from the
// volume's centre, which the camera orbits. 1 when the foreground fills the
// volume; at most 4.
float framingZoom(const Dataset& dataset, const std::vector<ChannelSettings>& channels,
                  std::size_t frame = 0);

void exposeChannels(const Dataset& dataset, std::vector<ChannelSettings>& channels,
                    std::size_t frame = 0);

}  // namespace fluxel

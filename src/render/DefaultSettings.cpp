#include "render/DefaultSettings.h"

#include <algorithm>
#include <cmath>

#include "process/AutoLevels.h"
#include "render/CpuRenderer.h"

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

std::vector<AutoLevels> seriesLevels(const Dataset& dataset, std::size_t frame) {
  const std::size_t frames = dataset.frameCount();
  const std::size_t channels = dataset.channelCount();
  std::vector<AutoLevels> levels(channels);
  if (frames <= 1) {
    for (std::size_t c = 0; c < channels; ++c)
      levels[c] = autoLevels(dataset.volume(c, frame));
    return levels;
  }
  // One range for the whole series, so that brightness does not flicker
  // from one time point to the next: from up to five time points spread
  // over it (first and last included), the middle of their lows and the
  // largest of their highs, so that the brightest time point is not
  // saturated. A streamed series reads the ones it does not hold.
  const std::size_t samples = std::min<std::size_t>(frames, 5);
  std::vector<std::vector<double>> lows(channels);
  for (AutoLevels& l : levels)
    l.high = 0.0;
  for (std::size_t i = 0; i < samples; ++i) {
    const std::size_t f = i * (frames - 1) / (samples - 1);
    dataset.withFrame(f, [&](const std::vector<const Volume*>& volumes) {
      for (std::size_t c = 0; c < channels; ++c) {
        const AutoLevels one = autoLevels(*volumes[c]);
        lows[c].push_back(one.low);
        levels[c].high = std::max(levels[c].high, one.high);
        if (f == frame) {
          levels[c].background = one.background;
          levels[c].noise = one.noise;
        }
      }
    });
  }
  for (std::size_t c = 0; c < channels; ++c) {
    std::vector<double>& l = lows[c];
    std::nth_element(l.begin(), l.begin() + static_cast<std::ptrdiff_t>(l.size() / 2), l.end());
    levels[c].low = l[l.size() / 2];
    levels[c].high = std::max(levels[c].high, levels[c].low + 1e-6);
  }
  return levels;
}

namespace {

ChannelSettings channelDefaults(const Dataset& dataset, std::size_t channel, std::size_t frame,
                                const AutoLevels& levels) {
  ChannelSettings s;
  const ChannelInfo& info = dataset.channels().at(channel);
  s.color = info.color.value_or(defaultChannelColor(channel, dataset.channelCount()));
  // A colour LUT of black or near black would hide the channel.
  if (std::max({s.color.r, s.color.g, s.color.b}) < 0.2f) {
    s.color = defaultChannelColor(channel, dataset.channelCount());
  }
  s.rangeMin = static_cast<float>(levels.low);
  s.rangeMax = static_cast<float>(std::max(levels.high, levels.low + 1e-6));
  // A display range the file holds (OME-Zarr's omero window) is the one the
  // user chose where the data were made: it wins over ours.
  if (info.displayRange && info.displayRange->y > info.displayRange->x) {
    s.rangeMin = static_cast<float>(info.displayRange->x);
    s.rangeMax = static_cast<float>(info.displayRange->y);
  }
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

}  // namespace

ChannelSettings defaultChannelSettings(const Dataset& dataset, std::size_t channel,
                                       std::size_t frame) {
  return channelDefaults(dataset, channel, frame, seriesLevels(dataset, frame).at(channel));
}

std::vector<ChannelSettings> allChannelDefaults(const Dataset& dataset, std::size_t frame) {
  return allChannelDefaults(dataset, seriesLevels(dataset, frame), frame);
}

std::vector<ChannelSettings> allChannelDefaults(const Dataset& dataset,
                                                const std::vector<AutoLevels>& levels,
                                                std::size_t frame) {
  std::vector<ChannelSettings> all;
  for (std::size_t c = 0; c < dataset.channelCount(); ++c)
    all.push_back(channelDefaults(dataset, c, frame, levels[c]));
  return all;
}

float framingZoom(const Dataset& dataset, const std::vector<ChannelSettings>& channels,
                  std::size_t frame) {
  const Extent e = dataset.extent();
  const std::size_t n[3] = {e.x, e.y, e.z};
  // Every other voxel along each axis is plenty to find a box.
  std::vector<std::size_t> counts[3] = {
      std::vector<std::size_t>(e.x), std::vector<std::size_t>(e.y), std::vector<std::size_t>(e.z)};
  std::size_t total = 0;
  for (std::size_t c = 0; c < channels.size() && c < dataset.channelCount(); ++c) {
    const ChannelSettings& s = channels[c];
    if (!s.visible)
      continue;
    const double threshold = s.rangeMin + static_cast<double>(s.low) * (s.rangeMax - s.rangeMin);
    const Volume& v = dataset.volume(c, frame);
    visitVoxelType(v.type(), [&](auto tag) {
      using T = decltype(tag);
      const auto voxels = v.voxels<T>();
      for (std::size_t z = 0; z < e.z; z += 2) {
        for (std::size_t y = 0; y < e.y; y += 2) {
          const T* line = voxels.data() + v.index(0, y, z);
          for (std::size_t x = 0; x < e.x; x += 2) {
            if (static_cast<double>(line[x]) > threshold) {
              ++counts[0][x];
              ++counts[1][y];
              ++counts[2][z];
              ++total;
            }
          }
        }
      }
    });
  }
  if (total < 64)
    return 1.0f;
  const glm::dvec3 spacing = dataset.spacing();
  double fg = 0.0, whole = 0.0;
  for (int a = 0; a < 3; ++a) {
    // The 0.5th and 99.5th percentiles of the coordinate.
    std::size_t lo = n[a], hi = n[a] - 1, seen = 0;
    for (std::size_t i = 0; i < n[a]; ++i) {
      seen += counts[a][i];
      if (lo == n[a] && seen * 200 > total)
        lo = i;
      if (seen * 200 >= total * 199) {
        hi = i;
        break;
      }
    }
    lo = std::min(lo, hi);
    const double centre = 0.5 * static_cast<double>(n[a]);
    const double reach = std::max(std::abs(static_cast<double>(lo) - centre),
                                  std::abs(static_cast<double>(hi) + 1.0 - centre)) *
                         spacing[a];
    fg += reach * reach;
    whole += centre * centre * spacing[a] * spacing[a];
  }
  if (fg <= 0.0)
    return 1.0f;
  const double zoom = std::sqrt(whole / fg);
  return zoom < 1.15 ? 1.0f : static_cast<float>(std::min(zoom, 4.0));
}

void exposeChannels(const Dataset& dataset, std::vector<ChannelSettings>& channels,
                    std::size_t frame) {
  constexpr std::size_t kPreview = 48;
  constexpr float kTarget = 0.8f;         // the brightest pixels' level
  constexpr float kMaxLuminance = 10.0f;  // the setting's upper bound
  CpuRenderer renderer;
  for (std::size_t c = 0; c < channels.size() && c < dataset.channelCount(); ++c) {
    ChannelSettings& s = channels[c];
    if (!s.visible || s.luminance <= 0.0f)
      continue;
    FrameRequest r;
    r.width = r.height = kPreview;
    r.jitter = false;
    r.channels.push_back({&dataset.volume(c, frame), s});
    // A coarser level of a pyramid is metered as the views draw it: opacity
    // per step of the finest level's spacing (ProjectScene does the same).
    if (const auto& finest = dataset.finestSpacing())
      r.opacitySpacing = static_cast<float>(std::min({finest->x, finest->y, finest->z}));
    const Image preview = renderer.render(r);
    std::vector<std::uint8_t> lit;
    for (std::size_t i = 0; i < kPreview * kPreview; ++i) {
      const std::uint8_t* px = &preview.rgba[i * 4];
      const std::uint8_t v = std::max({px[0], px[1], px[2]});
      if (v > 1)
        lit.push_back(v);
    }
    if (lit.size() < kPreview * kPreview / 200)
      continue;  // nothing to meter
    const auto nth = lit.begin() + static_cast<long>(lit.size() * 99 / 100);
    std::nth_element(lit.begin(), nth, lit.end());
    const float level = static_cast<float>(*nth) / 255.0f;
    if (level >= kTarget)
      continue;
    s.luminance = std::min(s.luminance * kTarget / level, kMaxLuminance);
  }
}

}  // namespace fluxel

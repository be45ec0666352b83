#include "scene/FinestSample.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <memory>

#include "core/BrickSource.h"
#include "core/Error.h"
#include "core/Parallel.h"
#include "io/ReaderRegistry.h"

namespace fluxel {

std::optional<Dataset> finestSample(const Dataset& level, std::size_t frame, std::size_t budget) {
  if (!level.finestSpacing() || level.source().empty())
    return std::nullopt;
  try {
    ReadOptions read;
    if (!level.series().empty()) {
      const std::vector<SeriesInfo> series = listSeries(level.source());
      const auto found = std::find_if(series.begin(), series.end(), [&](const SeriesInfo& s) {
        return s.name == level.series();
      });
      if (found == series.end())
        return std::nullopt;
      read.series = static_cast<std::size_t>(found - series.begin());
    }
    const std::shared_ptr<const BrickSource> source = openBrickSource(level.source(), read);
    if (!source || source->channels() != level.channelCount() || frame >= source->frames() ||
        source->type() != level.type())
      return std::nullopt;
    const BrickLevel& finest = source->levels().front();
    const Extent grid = finest.bricks();
    // The grid's points, the middle first: bricks at 1/6, 1/2 and 5/6 of
    // each axis (fewer where the level has fewer bricks).
    std::vector<std::array<std::uint32_t, 3>> at;
    auto positions = [](std::size_t n) {
      std::vector<std::uint32_t> p;
      for (std::size_t i = 0; i < std::min<std::size_t>(n, 3); ++i)
        p.push_back(
            static_cast<std::uint32_t>((2 * i + 1) * n / (2 * std::min<std::size_t>(n, 3))));
      return p;
    };
    for (std::uint32_t z : positions(grid.z))
      for (std::uint32_t y : positions(grid.y))
        for (std::uint32_t x : positions(grid.x))
          at.push_back({x, y, z});
    const auto middle = [&](const std::array<std::uint32_t, 3>& p) {
      double d = 0.0;
      const std::size_t n[3] = {grid.x, grid.y, grid.z};
      for (int a = 0; a < 3; ++a) {
        const double off = (static_cast<double>(p[a]) + 0.5) / static_cast<double>(n[a]) - 0.5;
        d += off * off;
      }
      return d;
    };
    std::stable_sort(at.begin(), at.end(),
                     [&](const auto& a, const auto& b) { return middle(a) < middle(b); });
    std::vector<BrickKey> keys;
    std::size_t bytes = 0;
    for (const auto& p : at) {
      BrickKey key;
      key.frame = static_cast<std::uint32_t>(frame);
      key.x = p[0];
      key.y = p[1];
      key.z = p[2];
      const std::size_t each = source->brickBytes(key) * level.channelCount();
      if (!keys.empty() && bytes + each > budget)
        break;
      bytes += each;
      for (std::size_t c = 0; c < level.channelCount(); ++c) {
        key.channel = static_cast<std::uint32_t>(c);
        keys.push_back(key);
      }
    }
    std::vector<std::vector<std::byte>> voxels(keys.size());
    parallelFor(0, keys.size(), 0, [&](std::size_t i) { voxels[i] = source->readBrick(keys[i]); });

    const std::size_t channels = level.channelCount();
    Dataset sample(level.channels(), 1);
    for (std::size_t c = 0; c < channels; ++c) {
      std::size_t total = 0;
      for (std::size_t i = c; i < keys.size(); i += channels)
        total += voxels[i].size();
      const std::size_t each = bytesPerVoxel(level.type());
      Volume v = Volume::allocate(level.type(), {total / each, 1, 1});
      v.setSpacing(finest.spacing);
      std::size_t offset = 0;
      for (std::size_t i = c; i < keys.size(); i += channels) {
        std::memcpy(v.bytes().data() + offset, voxels[i].data(), voxels[i].size());
        offset += voxels[i].size();
      }
      sample.setVolume(c, 0, std::move(v));
    }
    sample.setSource(level.source());
    return sample;
  } catch (const Error&) {
    return std::nullopt;  // the level's own looks
  }
}

}  // namespace fluxel

#include "scene/BrickView.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <utility>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "core/Parallel.h"

namespace fluxel {

namespace {

constexpr std::size_t kMaxErrors = 8;

// How many level-0 voxels one voxel of `level` spans along each axis.
glm::dvec3 factorOf(const BrickSource& source, std::size_t level) {
  const BrickLevel& l0 = source.levels()[0];
  const BrickLevel& l = source.levels()[level];
  return glm::max(glm::round(l.spacing / l0.spacing), glm::dvec3(1.0));
}

// How many voxels of `fine` one voxel of `coarse` spans along each axis.
Extent ratioOf(const BrickSource& source, std::size_t coarse, std::size_t fine) {
  const glm::dvec3 r =
      glm::max(glm::round(factorOf(source, coarse) / factorOf(source, fine)), glm::dvec3(1.0));
  return {static_cast<std::size_t>(r.x), static_cast<std::size_t>(r.y),
          static_cast<std::size_t>(r.z)};
}

VoxelBox intersect(const VoxelBox& a, const VoxelBox& b) {
  return {std::max(a.x0, b.x0), std::max(a.y0, b.y0), std::max(a.z0, b.z0),
          std::min(a.x1, b.x1), std::min(a.y1, b.y1), std::min(a.z1, b.z1)};
}

// The bricks of one channel of a level that meet `box`, in x-fastest order.
std::vector<BrickKey> bricksMeeting(const BrickSource& source, std::size_t level, std::size_t frame,
                                    std::size_t channel, const VoxelBox& box) {
  const BrickLevel& l = source.levels()[level];
  std::vector<BrickKey> keys;
  if (box.empty())
    return keys;
  for (std::size_t z = box.z0 / l.brick.z; z * l.brick.z < box.z1; ++z)
    for (std::size_t y = box.y0 / l.brick.y; y * l.brick.y < box.y1; ++y)
      for (std::size_t x = box.x0 / l.brick.x; x * l.brick.x < box.x1; ++x)
        keys.push_back({static_cast<std::uint32_t>(level), static_cast<std::uint32_t>(frame),
                        static_cast<std::uint32_t>(channel), static_cast<std::uint32_t>(x),
                        static_cast<std::uint32_t>(y), static_cast<std::uint32_t>(z)});
  return keys;
}

// Copies the part of `brick` inside `box` into `out` (the box's voxels).
void copyFine(const Brick& brick, const VoxelBox& box, std::size_t bpv, Volume& out) {
  const VoxelBox part = intersect(brick.box, box);
  const Extent be = brick.box.extent();
  const std::size_t row = (part.x1 - part.x0) * bpv;
  auto dst = out.bytes();
  for (std::size_t z = part.z0; z < part.z1; ++z)
    for (std::size_t y = part.y0; y < part.y1; ++y) {
      const std::size_t from =
          (((z - brick.box.z0) * be.y + (y - brick.box.y0)) * be.x + (part.x0 - brick.box.x0)) *
          bpv;
      std::memcpy(dst.data() + out.index(part.x0 - box.x0, y - box.y0, z - box.z0) * bpv,
                  brick.voxels.data() + from, row);
    }
}

// Zeros `region` (inside `box`) of `out` (the box's voxels).
void zeroRegion(const VoxelBox& region, const VoxelBox& box, std::size_t bpv, Volume& out) {
  const std::size_t row = (region.x1 - region.x0) * bpv;
  auto dst = out.bytes();
  for (std::size_t z = region.z0; z < region.z1; ++z)
    for (std::size_t y = region.y0; y < region.y1; ++y)
      std::memset(dst.data() + out.index(region.x0 - box.x0, y - box.y0, z - box.z0) * bpv, 0, row);
}

// Fills `region` (voxels of the fine level, inside `box`) from the bricks
// of the coarser level `coarse`, when every one it needs is read; false
// (nothing written) otherwise.
bool fillCoarse(BrickCache& cache, const BrickKey& fineKey, std::size_t coarse,
                const VoxelBox& region, const VoxelBox& box, std::size_t bpv, Volume& out) {
  const BrickSource& source = cache.source();
  const Extent r = ratioOf(source, coarse, fineKey.level);
  const BrickLevel& cl = source.levels()[coarse];
  const auto down = [](std::size_t v, std::size_t ratio, std::size_t extent) {
    return std::min(v / ratio, extent - 1);
  };
  const VoxelBox mapped{
      down(region.x0, r.x, cl.extent.x),         down(region.y0, r.y, cl.extent.y),
      down(region.z0, r.z, cl.extent.z),         down(region.x1 - 1, r.x, cl.extent.x) + 1,
      down(region.y1 - 1, r.y, cl.extent.y) + 1, down(region.z1 - 1, r.z, cl.extent.z) + 1};
  const std::vector<BrickKey> keys =
      bricksMeeting(source, coarse, fineKey.frame, fineKey.channel, mapped);
  std::vector<std::shared_ptr<const Brick>> bricks;
  for (const BrickKey& k : keys) {
    std::shared_ptr<const Brick> b = cache.find(k);
    if (!b || b->failed())
      return false;
    bricks.push_back(std::move(b));
  }
  const std::size_t bx0 = keys.front().x, by0 = keys.front().y, bz0 = keys.front().z;
  const std::size_t nx = keys.back().x - bx0 + 1, ny = keys.back().y - by0 + 1;
  auto dst = out.bytes();
  for (std::size_t z = region.z0; z < region.z1; ++z) {
    const std::size_t mz = down(z, r.z, cl.extent.z);
    const std::size_t bz = mz / cl.brick.z - bz0;
    for (std::size_t y = region.y0; y < region.y1; ++y) {
      const std::size_t my = down(y, r.y, cl.extent.y);
      const std::size_t by = my / cl.brick.y - by0;
      for (std::size_t x = region.x0; x < region.x1; ++x) {
        const std::size_t mx = down(x, r.x, cl.extent.x);
        const Brick& b = *bricks[(bz * ny + by) * nx + (mx / cl.brick.x - bx0)];
        const Extent be = b.box.extent();
        const std::size_t from =
            (((mz - b.box.z0) * be.y + (my - b.box.y0)) * be.x + (mx - b.box.x0)) * bpv;
        std::memcpy(dst.data() + out.index(x - box.x0, y - box.y0, z - box.z0) * bpv,
                    b.voxels.data() + from, bpv);
      }
    }
  }
  return true;
}

}  // namespace

VoxelBox wholeLevel(const BrickSource& source, std::size_t level) {
  const Extent e = source.levels().at(level).extent;
  return {0, 0, 0, e.x, e.y, e.z};
}

std::vector<BrickKey> bricksFor(const BrickSource& source, const BrickRequest& request) {
  const VoxelBox box = intersect(request.box, wholeLevel(source, request.level));
  std::vector<BrickKey> keys;
  for (std::size_t c = 0; c < source.channels(); ++c) {
    const std::vector<BrickKey> some = bricksMeeting(source, request.level, request.frame, c, box);
    keys.insert(keys.end(), some.begin(), some.end());
  }
  // Nearest the box's centre first (then by channel, for a stable order).
  const BrickLevel& l = source.levels()[request.level];
  const glm::dvec3 centre(0.5 * static_cast<double>(box.x0 + box.x1),
                          0.5 * static_cast<double>(box.y0 + box.y1),
                          0.5 * static_cast<double>(box.z0 + box.z1));
  const auto distance = [&](const BrickKey& k) {
    const glm::dvec3 mid((static_cast<double>(k.x) + 0.5) * static_cast<double>(l.brick.x),
                         (static_cast<double>(k.y) + 0.5) * static_cast<double>(l.brick.y),
                         (static_cast<double>(k.z) + 0.5) * static_cast<double>(l.brick.z));
    const glm::dvec3 d = (mid - centre) * l.spacing;
    return glm::dot(d, d);
  };
  std::stable_sort(keys.begin(), keys.end(),
                   [&](const BrickKey& a, const BrickKey& b) { return distance(a) < distance(b); });
  return keys;
}

std::vector<BrickKey> wantedFor(const BrickSource& source, const BrickRequest& request) {
  const std::size_t coarsest = source.levels().size() - 1;
  std::vector<BrickKey> keys;
  if (request.level != coarsest)
    keys = bricksFor(source, {coarsest, request.frame, wholeLevel(source, coarsest)});
  const std::vector<BrickKey> fine = bricksFor(source, request);
  keys.insert(keys.end(), fine.begin(), fine.end());
  return keys;
}

AssembledView assemble(BrickCache& cache, const BrickRequest& request) {
  const BrickSource& source = cache.source();
  const std::size_t level = request.level;
  const VoxelBox box = intersect(request.box, wholeLevel(source, level));
  const std::size_t bpv = bytesPerVoxel(source.type());
  // The bricks meeting the box cut it into regions, each written once
  // (copied, stood in for by a coarser level or left a hole of zeros): the
  // channels are allocated without zeroing and filled region by region on
  // every core, since touching a part of some GiB for the first time costs
  // as much as the copy.
  std::vector<Volume> channels;
  std::vector<std::pair<std::size_t, BrickKey>> regions;
  for (std::size_t c = 0; c < source.channels(); ++c) {
    Volume v = Volume::allocate(source.type(), box.extent());
    v.setSpacing(source.levels()[level].spacing);
    v.setUnit(source.unit());
    channels.push_back(std::move(v));
    for (const BrickKey& key : bricksMeeting(source, level, request.frame, c, box))
      regions.emplace_back(c, key);
  }
  enum class Filled : std::uint8_t { fine, coarse, missing, failed };
  std::vector<Filled> filled(regions.size());
  std::vector<std::string> errors(regions.size());
  parallelFor(0, regions.size(), 0, [&](std::size_t i) {
    const auto& [c, key] = regions[i];
    Volume& v = channels[c];
    const std::shared_ptr<const Brick> brick = cache.find(key);
    if (brick && !brick->failed()) {
      copyFine(*brick, box, bpv, v);
      filled[i] = Filled::fine;
      return;
    }
    const VoxelBox region = intersect(source.brickBox(key), box);
    if (brick) {  // failed: a hole, so that the damage shows
      zeroRegion(region, box, bpv, v);
      filled[i] = Filled::failed;
      errors[i] = brick->error;
      return;
    }
    bool stoodIn = false;
    for (std::size_t m = level + 1; m < source.levels().size() && !stoodIn; ++m)
      stoodIn = fillCoarse(cache, key, m, region, box, bpv, v);
    if (!stoodIn)
      zeroRegion(region, box, bpv, v);
    filled[i] = stoodIn ? Filled::coarse : Filled::missing;
  });
  AssembledView out;
  for (std::size_t i = 0; i < regions.size(); ++i) {
    switch (filled[i]) {
      case Filled::fine:
        ++out.fine;
        break;
      case Filled::coarse:
        ++out.coarse;
        break;
      case Filled::missing:
        ++out.missing;
        break;
      case Filled::failed:
        ++out.failed;
        if (out.errors.size() < kMaxErrors)
          out.errors.push_back(errors[i]);
        break;
    }
  }
  out.channels = std::move(channels);
  return out;
}

VoxelBox boxAtLevel(const BrickSource& source, const VoxelBox& box0, std::size_t level) {
  const glm::dvec3 f = factorOf(source, level);
  const Extent e = source.levels().at(level).extent;
  const auto lo = [](std::size_t v, double factor) {
    return static_cast<std::size_t>(std::floor(static_cast<double>(v) / factor));
  };
  const auto hi = [](std::size_t v, double factor, std::size_t extent) {
    return std::min(extent, static_cast<std::size_t>(std::ceil(static_cast<double>(v) / factor)));
  };
  return {std::min(lo(box0.x0, f.x), e.x), std::min(lo(box0.y0, f.y), e.y),
          std::min(lo(box0.z0, f.z), e.z), hi(box0.x1, f.x, e.x),
          hi(box0.y1, f.y, e.y),           hi(box0.z1, f.z, e.z)};
}

std::size_t levelForFootprint(const BrickSource& source, double footprint, const VoxelBox& box0,
                              std::size_t maxBytes) {
  const auto& levels = source.levels();
  std::size_t level = 0;
  for (std::size_t l = 1; l < levels.size(); ++l) {
    if (std::max(levels[l].spacing.x, levels[l].spacing.y) <= footprint * (1.0 + 1e-9))
      level = l;
  }
  const std::size_t perVoxel = source.channels() * bytesPerVoxel(source.type());
  while (maxBytes > 0 && level + 1 < levels.size() &&
         boxAtLevel(source, box0, level).extent().voxelCount() * perVoxel > maxBytes)
    ++level;
  return level;
}

}  // namespace fluxel

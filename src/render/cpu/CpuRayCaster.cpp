#include "render/cpu/CpuRayCaster.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <vector>

#include "core/Parallel.h"
#include "process/Downsample.h"
#include "render/BlockRanges.h"
#include "render/PassPlan.h"
#include "render/RayGeometry.h"
#include "render/VolumeCache.h"
#include "render/cpu/MarchVolume.h"
#include "render/cpu/MeshRaster.h"
#include "render/cpu/RayMarch.h"

namespace fluxel {

namespace {

using march::f4;
using march::i4;
using march::kLanes;
using march::MarchFrame;
using march::MarchSetup;
using march::RayState;

MarchSetup setupMarch(const FrameRequest& request, const std::vector<SlotBlend>& blends,
                      std::size_t index, const March& march, const MarchVolume& volume,
                      const RayGeometry& geo) {
  MarchSetup m;
  m.sampleRate = march.sampleRate;
  m.slotCount = march.slotCount;
  m.mixedSlot = march.mixedSlot;
  m.slotBase = march.slotBase;
  m.mipSlots = marchMipSlots(blends, index);
  m.volume = &volume;
  float scale[kLanes] = {}, bias[kLanes] = {}, low[kLanes] = {}, high[kLanes] = {};
  float offset[kLanes] = {}, riseInv[kLanes] = {}, riseOne[kLanes] = {}, fallInv[kLanes] = {};
  float fallOne[kLanes] = {}, gammaInv[kLanes] = {1, 1, 1, 1}, alpha[kLanes] = {};
  float bLo[kLanes] = {}, bHi[kLanes] = {}, ambient[kLanes] = {}, diffuse[kLanes] = {};
  float specular[kLanes] = {}, shininess[kLanes] = {}, red[kLanes] = {}, green[kLanes] = {};
  float blue[kLanes] = {};
  unsigned mip = 0, composited = 0, shade = 0, boundary = 0, mixed = 0, independent = 0;
  for (std::size_t i = 0; i < march.channels.size(); ++i) {
    const std::size_t c = march.channels[i];
    const std::size_t k = c % kLanes;
    const RenderChannel& rc = request.channels[c];
    const shader::ChannelTf tf = channelTf(rc.settings);
    const ValueMap map = valueMap(*rc.volume, rc.settings);
    const bool isMip = march.slotOf[i] != march.mixedSlot && rc.settings.mip;
    m.slotOf[k] = march.slotOf[i];
    scale[k] = map.scale * volume.normalization();
    bias[k] = map.bias;
    low[k] = tf.low;
    high[k] = tf.high;
    offset[k] = tf.offset;
    riseInv[k] = tf.offset > tf.low ? 1.0f / (tf.offset - tf.low) : 0.0f;
    riseOne[k] = tf.offset > tf.low ? 0.0f : 1.0f;
    fallInv[k] = tf.high > tf.offset ? 1.0f / (tf.high - tf.offset) : 0.0f;
    fallOne[k] = tf.high > tf.offset ? 0.0f : 1.0f;
    gammaInv[k] = tf.gammaInv;
    alpha[k] = tf.alpha;
    bLo[k] = 0.5f * tf.boundary;
    bHi[k] = tf.boundary;
    ambient[k] = tf.ambient;
    diffuse[k] = tf.diffuse;
    specular[k] = tf.specular;
    shininess[k] = tf.shininess;
    red[k] = tf.color.r;
    green[k] = tf.color.g;
    blue[k] = tf.color.b;
    const unsigned bit = 1u << k;
    if (isMip) {
      mip |= bit;
      continue;
    }
    composited |= bit;
    if (tf.shading)
      shade |= bit;
    if (tf.boundary > 0.0f)
      boundary |= bit;
    if (tf.gammaInv != 1.0f)
      m.anyGamma = true;
    if (march.slotOf[i] == march.mixedSlot)
      mixed |= bit;
    else
      independent |= bit;
    if (march.slotOf[i] != march.mixedSlot)
      m.laneSlotBit[k] = 1u << march.slotOf[i];
  }
  auto vec = [](const float(&v)[kLanes]) { return f4{v[0], v[1], v[2], v[3]}; };
  m.scale = vec(scale);
  m.bias = vec(bias);
  m.low = vec(low);
  m.high = vec(high);
  m.offset = vec(offset);
  m.riseInv = vec(riseInv);
  m.riseOne = vec(riseOne);
  m.fallInv = vec(fallInv);
  m.fallOne = vec(fallOne);
  m.gammaInv = vec(gammaInv);
  m.alpha = vec(alpha);
  m.boundaryLo = vec(bLo);
  m.boundaryHi = vec(bHi);
  m.ambient = vec(ambient);
  m.diffuse = vec(diffuse);
  m.specular = vec(specular);
  m.shininess = vec(shininess);
  m.red = vec(red);
  m.green = vec(green);
  m.blue = vec(blue);
  // Central differences span two voxels; y and z run against world y, z.
  m.gradX = m.scale / (2.0f * geo.spacing.x);
  m.gradY = -m.scale / (2.0f * geo.spacing.y);
  m.gradZ = -m.scale / (2.0f * geo.spacing.z);
  m.mip = simd::laneMask(mip);
  m.composited = simd::laneMask(composited);
  m.shade = simd::laneMask(shade);
  m.boundary = simd::laneMask(boundary);
  m.mixed = simd::laneMask(mixed);
  m.independent = simd::laneMask(independent);
  m.anyMip = mip != 0;
  m.anyComposited = composited != 0;
  m.anyShade = shade != 0;
  m.anyBoundary = boundary != 0;
  m.anyMixed = mixed != 0;
  const std::vector<unsigned> hiders = slotHiders(blends, index, march.slotCount);
  for (unsigned opaque = 0; opaque < m.finished.size(); ++opaque) {
    bool done = true;
    for (int slot = 0; slot < m.slotCount; ++slot)
      done = done && (opaque & ((1u << slot) | hiders[static_cast<std::size_t>(slot)])) != 0;
    m.finished[opaque] = done;
  }
  std::array<bool, kLanes> inMarch{};
  for (std::size_t c : march.channels)
    inMarch[c % kLanes] = true;
  for (unsigned opaque = 0; opaque < m.liveLanes.size(); ++opaque) {
    unsigned live = 0;
    for (std::size_t k = 0; k < kLanes; ++k) {
      const int slot = m.slotOf[k];
      if (inMarch[k] && (opaque & ((1u << slot) | hiders[static_cast<std::size_t>(slot)])) == 0)
        live |= 1u << k;
    }
    m.liveLanes[opaque] = simd::laneMask(live);
  }
  if (march.mixedSlot >= 0)
    m.mixedSlotBit = 1u << march.mixedSlot;
  return m;
}

}  // namespace

// A volume at half resolution, for previews.
struct HalfResolution {
  std::vector<const Volume*> sources;
  Volume volume;
  const std::vector<const Volume*>& volumes() const { return sources; }
};

struct CpuRayCaster::Impl {
  CpuRayCasterOptions options;
  VolumeCache<MarchVolume> cache;
  VolumeCache<HalfResolution> halves;
  std::uint64_t frame = 0;
  Stats stats;

  // Empty-space skipping of a march, by lane (bit k: lane k may show): per
  // block and per voxel-cell pair. Kept by what it depends on, so camera
  // moves and tiles reuse it.
  struct SkipEntry {
    std::vector<std::uint8_t> blocks, pairs;
    std::uint64_t lastFrame = 0;
    std::chrono::steady_clock::time_point lastUse;
  };
  std::map<std::vector<double>, SkipEntry> skipCache;

  const SkipEntry& skipping(const FrameRequest& request, const March& march,
                            const MarchVolume& volume, const MarchSetup& setup) {
    std::vector<double> key = {static_cast<double>(reinterpret_cast<std::uintptr_t>(&volume))};
    for (std::size_t k = 0; k < kLanes; ++k)
      key.insert(key.end(), {setup.scale[k], setup.bias[k], setup.low[k], setup.high[k]});
    // The volumes' ids too: a copy made for new volumes (the next time point
    // of a streamed series) may take a freed copy's address.
    for (std::size_t c : march.channels) {
      key.insert(key.end(),
                 {static_cast<double>(c), static_cast<double>(request.channels[c].volume->id()),
                  static_cast<double>(request.channels[c].volume->version())});
    }
    SkipEntry& entry = skipCache[key];
    entry.lastFrame = frame;
    entry.lastUse = std::chrono::steady_clock::now();
    if (!entry.pairs.empty())
      return entry;
    std::vector<const BlockRanges*> ranges;
    std::vector<unsigned> laneBits;
    unsigned lanes = 0;
    for (std::size_t c : march.channels) {
      ranges.push_back(&volume.blockRanges(c % kLanes));
      laneBits.push_back(1u << (c % kLanes));
      lanes |= laneBits.back();
    }
    entry.blocks = marchOccupancy(request, march, ranges, laneBits);
    const auto& grid = volume.pairGrid();
    entry.pairs.resize(grid[0] * grid[1] * grid[2]);
    visitVoxelType(volume.type(), [&](auto tag) {
      using T = decltype(tag);
      const T* mx = volume.pairMax<T>();
      const float margin = 1e-4f;
      parallelFor(0, grid[2], options.threads, [&](std::size_t z) {
        const std::size_t begin = z * grid[0] * grid[1], end = begin + grid[0] * grid[1];
        for (std::size_t i = begin; i < end; ++i) {
          unsigned bits = 0;
          for (std::size_t k = 0; k < kLanes; ++k) {
            const float v = static_cast<float>(mx[i * kLanes + k]) * setup.scale[k] + setup.bias[k];
            if (v >= setup.low[k] - margin)
              bits |= 1u << k;
          }
          entry.pairs[i] = static_cast<std::uint8_t>(bits & lanes);
        }
      });
    });
    return entry;
  }

  // The meshes transformed and binned for the last frame drawn, kept for
  // its other tiles (and the next frame while nothing moves).
  std::vector<float> meshKey;
  MeshFrame meshFrameCache;
  const MeshFrame& meshFrame(const std::vector<FrameMesh>& meshes, const RayGeometry& geo,
                             const FrameRequest& request) {
    std::vector<float> key = {static_cast<float>(request.width),
                              static_cast<float>(request.height)};
    auto add = [&](const glm::mat4& m) {
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r)
          key.push_back(m[c][r]);
    };
    add(geo.viewProjection);
    for (const FrameMesh& m : meshes) {
      // A mesh is not changed once made; its id tells meshes apart.
      const std::uint64_t id = m.mesh->id;
      key.push_back(static_cast<float>(id & 0xffffffu));
      key.push_back(static_cast<float>((id >> 24) & 0xffffffu));
      key.push_back(static_cast<float>(id >> 48));
      key.push_back(static_cast<float>(m.mesh->triangles.size()));
      add(m.toRay);
    }
    if (key != meshKey) {
      meshFrameCache = prepareMeshFrame(meshes, geo, request, options.threads);
      meshKey = std::move(key);
    }
    return meshFrameCache;
  }

  const MarchVolume& volumeFor(const std::vector<const Volume*>& volumes) {
    return cache.get(volumes, frame, [&] { return std::make_unique<MarchVolume>(volumes); });
  }

  const Volume& halfOf(const Volume* v) {
    return halves
        .get({v}, frame,
             [&] {
               auto h = std::make_unique<HalfResolution>();
               h->sources = {v};
               h->volume = halveResolution(*v, options.threads);
               return h;
             })
        .volume;
  }

  void evictUnused() {
    cache.evict(frame);
    halves.evict(frame);
    // Transfer functions change every frame while a slider moves: keep the
    // last frames' (several views may take turns) and the last second's.
    const auto now = std::chrono::steady_clock::now();
    for (auto it = skipCache.begin(); it != skipCache.end();) {
      const bool old =
          frame - it->second.lastFrame > 4 && now - it->second.lastUse > std::chrono::seconds(1);
      it = old ? skipCache.erase(it) : std::next(it);
    }
  }
};

CpuRayCaster::CpuRayCaster(CpuRayCasterOptions options) : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
}

CpuRayCaster::~CpuRayCaster() = default;

CpuRayCaster::Stats CpuRayCaster::lastFrameStats() const {
  return impl_->stats;
}

void CpuRayCaster::clearCache() {
  impl_->cache.clear();
  impl_->skipCache.clear();
  impl_->meshKey.clear();
  impl_->meshFrameCache = {};
}

Image CpuRayCaster::draw(const FrameRequest& request) {
  checkRequest(request);
  Impl& impl = *impl_;
  ++impl.frame;
  impl.evictUnused();
  MarchFrame frame;
  frame.request = &request;
  frame.geo = makeRayGeometry(request);
  frame.viewDepthRow = glm::vec4(frame.geo.view[0][2], frame.geo.view[1][2], frame.geo.view[2][2],
                                 frame.geo.view[3][2]);
  frame.region = drawnRegion(request);
  frame.skipping = impl.options.emptySpaceSkipping;
  const std::size_t W = frame.region.width, H = frame.region.height;
  impl.stats = {};
  const std::vector<RenderPass> passes = planPasses(request);
  std::vector<glm::vec4> accum(W * H, glm::vec4(0.0f));
  if (passes.empty() && request.meshes.empty())
    return finishFrame(accum, W, H, request.view.background);
  std::vector<March> marches;
  std::vector<SlotBlend> blends;
  planMarches(request, passes, marches, blends);

  // Previews (a sample rate scaled to half or less, as while dragging)
  // read the volumes at half resolution: as many samples, from data an
  // eighth the size (sampled at its own rate, without the aliasing of
  // skipping voxels), so that far fewer cache lines are read. The box, the
  // camera and the opacity per unit length stay the frame's.
  const Extent fullExtent = request.channels[0].volume->extent();
  const bool half = impl.options.halfResolutionPreviews && request.sampleRateScale <= 0.5f &&
                    std::min({fullExtent.x, fullExtent.y, fullExtent.z}) >= 16;
  float rateFactor = 1.0f;
  // The request's channels, four to a copy, visible or not (so hiding a
  // channel does not rebuild copies).
  std::vector<std::vector<const Volume*>> groups((request.channels.size() + kLanes - 1) / kLanes);
  for (std::size_t c = 0; c < request.channels.size(); ++c) {
    const Volume* v = request.channels[c].volume;
    groups[c / kLanes].push_back(half ? &impl.halfOf(v) : v);
  }
  if (half) {
    const Volume& h = *groups[0][0];
    frame.geo.extent = glm::vec3(h.extent().x, h.extent().y, h.extent().z);
    frame.geo.spacing = glm::vec3(h.spacing());
    // One step as long as at full resolution: the rate per (larger) voxel
    // grows by the spacing's factor along the finest axis.
    rateFactor = std::min({frame.geo.spacing.x, frame.geo.spacing.y, frame.geo.spacing.z}) /
                 frame.geo.minSpacing;
  }
  std::vector<MarchSetup> setups;
  for (std::size_t i = 0; i < marches.size(); ++i) {
    const March& march = marches[i];
    const MarchVolume& volume = impl.volumeFor(groups[march.texture]);
    MarchSetup& m = setups.emplace_back(setupMarch(request, blends, i, march, volume, frame.geo));
    m.sampleRate *= rateFactor;
    const auto& skip = impl.skipping(request, march, volume, m);
    m.cast = march::castFunction(volume.type());
    m.occupancy = skip.blocks.data();
    m.grid = volume.blockRanges(0).grid;
    m.pairOccupancy = skip.pairs.data();
    m.pairGrid = volume.pairGrid();
  }
  const std::size_t slotCount =
      marches.empty()
          ? 0
          : marches.back().slotBase + static_cast<std::size_t>(marches.back().slotCount);

  std::vector<shader::ChannelTf> blendTfs;  // a MIP slot's transfer function
  for (const SlotBlend& sb : blends)
    blendTfs.push_back(channelTf(request.channels[sb.channel].settings));

  // The nearest mesh surfaces per pixel (the view's peel layers): the
  // volume is marched in the parts between them, front to back.
  const std::vector<FrameMesh> meshes = frameMeshes(request);
  const std::size_t layers = peelLayerCount(request, meshes);
  const SurfaceLayers surfaces =
      layers == 0 ? SurfaceLayers{}
                  : rasterizeSurfaces(impl.meshFrame(meshes, frame.geo, request), meshes, frame.geo,
                                      request, layers, impl.options.threads);
  const float infinity = std::numeric_limits<float>::infinity();

  // Tiles of the region, so that neighbouring rays (which read neighbouring
  // voxels) run together on one thread and share its cache.
  constexpr std::size_t kTile = 32;
  const std::size_t tilesX = (W + kTile - 1) / kTile, tilesY = (H + kTile - 1) / kTile;
  std::atomic<std::uint64_t> rays{0}, samples{0}, shaded{0};
  parallelFor(0, tilesX * tilesY, impl.options.threads, [&](std::size_t tile) {
    const std::size_t x0 = tile % tilesX * kTile, y0 = tile / tilesX * kTile;
    const std::size_t x1 = std::min(x0 + kTile, W), y1 = std::min(y0 + kTile, H);
    std::vector<glm::vec4> slots(slotCount);
    std::uint64_t tileRays = 0, tileSamples = 0, tileShaded = 0;
    for (std::size_t y = y0; y < y1; ++y) {
      for (std::size_t x = x0; x < x1; ++x) {
        const std::size_t px = frame.region.x + x, py = frame.region.y + y;
        const std::size_t hitCount = meshes.empty() ? 0 : surfaces.countAt(x, y);
        const SurfaceHit* hits = meshes.empty() ? nullptr : surfaces.at(x, y);
        glm::vec4 dst(0.0f);
        float tBegin = -infinity;
        for (std::size_t part = 0; part <= hitCount; ++part) {
          const float tEnd = part < hitCount ? hits[part].t : infinity;
          for (const MarchSetup& m : setups) {
            const RayState st = m.cast(frame, m, px, py, tBegin, tEnd);
            ++tileRays;
            tileSamples += st.samples;
            tileShaded += st.shaded;
            for (std::size_t k = 0; k < kLanes; ++k) {
              if (!(m.mip[k] | m.independent[k]))
                continue;
              glm::vec4& slot = slots[m.slotBase + static_cast<std::size_t>(m.slotOf[k])];
              slot = m.mip[k] ? glm::vec4(st.maxValue[k], 0.0f, 0.0f, 0.0f)
                              : glm::vec4(st.r[k], st.g[k], st.b[k], st.a[k]);
            }
            if (m.mixedSlot >= 0)
              slots[m.slotBase + static_cast<std::size_t>(m.mixedSlot)] =
                  glm::vec4(st.mixR, st.mixG, st.mixB, st.mixA);
          }
          // The slots into this part of the ray, in blend order (blend.comp).
          glm::vec4 src(0.0f);
          for (std::size_t b = 0; b < blends.size(); ++b) {
            const SlotBlend& sb = blends[b];
            glm::vec4 s = slots[marches[sb.march].slotBase + static_cast<std::size_t>(sb.slot)];
            if (sb.mip)
              s = shader::mipSample(s.r, blendTfs[b]);
            src = shader::blendPass(src, s, sb.add);
          }
          dst = compositeUnder(dst, src);
          if (part < hitCount)
            dst = compositeUnder(dst, hits[part].color);
          if (dst.a > 0.995f)
            break;  // an opaque surface hides the rest
          tBegin = tEnd;
        }
        accum[y * W + x] = dst;
      }
    }
    rays += tileRays;
    samples += tileSamples;
    shaded += tileShaded;
  });
  impl.stats = {rays.load(), samples.load(), shaded.load()};
  return finishFrame(accum, W, H, request.view.background);
}

}  // namespace fluxel

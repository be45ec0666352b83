#include "render/cpu/CpuRayCaster.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <vector>

#include "core/Parallel.h"
#include "render/BlockRanges.h"
#include "render/PassPlan.h"
#include "render/RayGeometry.h"
#include "render/VolumeCache.h"
#include "render/cpu/MarchVolume.h"
#include "render/cpu/Simd4.h"

namespace fluxel {

namespace {

using simd::f4;
using simd::i4;
using simd::splat;
constexpr std::size_t kLanes = MarchVolume::kLanes;

struct Frame;
struct RayState;

// Everything constant over a march, per lane. Lane k is component k of the
// march volume: channel texture × 4 + k of the request.
struct MarchSetup {
  f4 scale, bias;  // normalized = stored × scale + bias
  f4 low, high, offset, riseInv, riseOne, fallInv, fallOne;
  f4 gammaInv, alpha, boundaryLo, boundaryHi, ambient, diffuse, specular, shininess;
  f4 red, green, blue;
  f4 gradX, gradY, gradZ;  // stored-unit differences to normalized gradient
  i4 mip, composited, shade, boundary, mixed, independent;
  bool anyGamma = false, anyBoundary = false, anyShade = false, anyMip = false;
  bool anyComposited = false, anyMixed = false;
  std::array<int, kLanes> slotOf{};
  int slotCount = 0, mixedSlot = -1;
  unsigned mipSlots = 0;
  // The shader's allOpaque() by the opaque slots' bits: every slot opaque,
  // or hidden under an opaque slot laid over it.
  std::array<bool, 1u << kLanes> finished{};
  // By the same bits: the composited lanes whose slot still shows (neither
  // opaque nor hidden), the only ones worth shading.
  std::array<i4, 1u << kLanes> liveLanes{};
  std::array<unsigned, kLanes> laneSlotBit{};  // independent lanes: their slot's bit
  unsigned mixedSlotBit = 0;
  float sampleRate = 1.0f;
  std::size_t slotBase = 0;
  const MarchVolume* volume = nullptr;
  RayState (*cast)(const Frame&, const MarchSetup&, std::size_t, std::size_t) = nullptr;
  const std::uint8_t* occupancy = nullptr;  // per block, bit k: lane k may show
  std::array<std::size_t, 3> grid{};
  const std::uint8_t* pairOccupancy = nullptr;  // the same per voxel-cell pair
  std::array<std::size_t, 3> pairGrid{};
};

// The frame's geometry, shared by every ray.
struct Frame {
  const FrameRequest* request = nullptr;
  RayGeometry geo;
  glm::vec4 viewDepthRow{0.0f};
  FrameRequest::Region region;
  bool skipping = true;
};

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

// The accumulators of one ray of a march: the mixed slot, one slot per
// independent lane, the maximum per MIP lane.
struct RayState {
  float mixR = 0, mixG = 0, mixB = 0, mixA = 0;
  f4 r = splat(0.0f), g = splat(0.0f), b = splat(0.0f), a = splat(0.0f);
  f4 maxValue = splat(-1.0f);

  // Bit s: slot s is opaque (MIP slots never are).
  FLUXEL_INLINE unsigned opaqueSlots(const MarchSetup& m) const {
    const i4 laneOpaque = a > splat(0.995f);
    unsigned opaque = 0;
    for (std::size_t k = 0; k < kLanes; ++k)
      opaque |= m.laneSlotBit[k] & static_cast<unsigned>(laneOpaque[k]);
    if (mixA > 0.995f)
      opaque |= m.mixedSlotBit;
    return opaque;
  }
};

// Trilinear interpolation of all lanes at voxel position u (voxel centres
// at integers), and, when asked, the central differences there: the
// trilinear interpolation of the voxels' central differences, which equals
// the difference of two interpolated samples a voxel apart as the GL
// renderer computes it. `p` points at voxel floor(u) of the padded copy;
// the value's eight voxels are kept for the gradient, which reads 24 more.
template <typename T>
struct Neighbourhood {
  const T* p;
  std::ptrdiff_t sy, sz;
  f4 fx, fy, fz;
  f4 c1[4], c2[4];  // voxels x0 and x0 + 1 of rows (y0, z0), (y1, z0), (y0, z1), (y1, z1)
  f4 rows[4];       // those rows interpolated along x

  FLUXEL_INLINE Neighbourhood(const T* voxel, std::ptrdiff_t strideY, std::ptrdiff_t strideZ,
                              glm::vec3 f)
      : p(voxel), sy(strideY), sz(strideZ), fx(splat(f.x)), fy(splat(f.y)), fz(splat(f.z)) {}

  FLUXEL_INLINE f4 at(std::ptrdiff_t dx, std::ptrdiff_t dy, std::ptrdiff_t dz) const {
    return simd::load4(p + dx * static_cast<std::ptrdiff_t>(kLanes) + dy * sy + dz * sz);
  }
  FLUXEL_INLINE static f4 lerp(f4 a, f4 b, f4 t) { return a + t * (b - a); }
  FLUXEL_INLINE f4 row(std::ptrdiff_t dy, std::ptrdiff_t dz) const {
    return lerp(at(0, dy, dz), at(1, dy, dz), fx);
  }

  FLUXEL_INLINE f4 value() {
    for (int r = 0; r < 4; ++r) {
      c1[r] = at(0, r & 1, r >> 1);
      c2[r] = at(1, r & 1, r >> 1);
      rows[r] = lerp(c1[r], c2[r], fx);
    }
    return lerp(lerp(rows[0], rows[1], fy), lerp(rows[2], rows[3], fy), fz);
  }

  // After value().
  FLUXEL_INLINE void gradient(f4& gx, f4& gy, f4& gz) const {
    const f4 one = splat(1.0f);
    f4 dx[4];
    for (int r = 0; r < 4; ++r) {
      const f4 a0 = at(-1, r & 1, r >> 1), a3 = at(2, r & 1, r >> 1);
      dx[r] = (one - fx) * (c2[r] - a0) + fx * (a3 - c1[r]);
    }
    gx = lerp(lerp(dx[0], dx[1], fy), lerp(dx[2], dx[3], fy), fz);
    const f4 dy0 = (one - fy) * (rows[1] - row(-1, 0)) + fy * (row(2, 0) - rows[0]);
    const f4 dy1 = (one - fy) * (rows[3] - row(-1, 1)) + fy * (row(2, 1) - rows[2]);
    gy = lerp(dy0, dy1, fz);
    const f4 dz0 = (one - fz) * (rows[2] - row(0, -1)) + fz * (row(0, 2) - rows[0]);
    const f4 dz1 = (one - fz) * (rows[3] - row(1, -1)) + fz * (row(1, 2) - rows[1]);
    gz = lerp(dz0, dz1, fy);
  }
};

// One ray of one march, as the GL shader's main() for a single brick.
template <typename T>
FLUXEL_INLINE RayState castRay(const Frame& frame, const MarchSetup& m, std::size_t px,
                               std::size_t py) {
  RayState st;
  const RayGeometry& g = frame.geo;
  const FrameRequest& request = *frame.request;
  const glm::vec2 ndc(
      (static_cast<float>(px) + 0.5f) / static_cast<float>(request.width) * 2.0f - 1.0f,
      1.0f - (static_cast<float>(py) + 0.5f) / static_cast<float>(request.height) * 2.0f);
  const glm::vec4 p0 = g.inverseViewProjection * glm::vec4(ndc, -1.0f, 1.0f);
  const glm::vec4 p1 = g.inverseViewProjection * glm::vec4(ndc, 1.0f, 1.0f);
  const glm::vec3 origin = glm::vec3(p0) / p0.w;
  const glm::vec3 dir = glm::normalize(glm::vec3(p1) / p1.w - origin);
  const glm::vec3 invDir = 1.0f / dir;
  const glm::vec3 half = g.halfSize;
  const glm::vec3 t0 = (-half - origin) * invDir, t1 = (half - origin) * invDir;
  const glm::vec3 lo = glm::min(t0, t1), hi = glm::max(t0, t1);
  const float tNear = std::max(std::max(lo.x, std::max(lo.y, lo.z)), 0.0f);
  const float tFar = std::min(hi.x, std::min(hi.y, hi.z));
  if (tFar <= tNear)
    return st;

  const float step = shader::voxelStep(dir, g.spacing) / m.sampleRate;
  const f4 exponent = splat(step / g.minSpacing);
  const float jitter = request.jitter
                           ? shader::pixelJitter(static_cast<shader::uint>(px),
                                                 static_cast<shader::uint>(py), request.frameIndex)
                           : 0.5f;
  const glm::vec3 tcOrigin((origin.x + half.x) / (2.0f * half.x),
                           (half.y - origin.y) / (2.0f * half.y),
                           (half.z - origin.z) / (2.0f * half.z));
  const glm::vec3 tcDir = glm::vec3(dir.x, -dir.y, -dir.z) / (2.0f * half);
  const glm::vec3 n = g.extent;
  const glm::vec3 blockSize = glm::vec3(BlockRanges::kBlock) / n;
  const float depthScale = 1.0f / (g.depthBack - g.depthFront);
  const ViewSettings& view = request.view;
  const f4 toEyeX = splat(-dir.x), toEyeY = splat(-dir.y), toEyeZ = splat(-dir.z);

  const MarchVolume& vol = *m.volume;
  const T* base = vol.data<T>();
  const std::ptrdiff_t sy = static_cast<std::ptrdiff_t>(vol.strideY());
  const std::ptrdiff_t sz = static_cast<std::ptrdiff_t>(vol.strideZ());
  const std::ptrdiff_t border = static_cast<std::ptrdiff_t>(MarchVolume::kBorder);

  // Samples are taken in two stages: the values along the ray, keeping the
  // visible samples (no branch on visibility, which is unpredictable); then
  // those samples shaded and composited in order. A stage holds kBatch
  // visible samples, so at most that many are looked at past the end.
  constexpr int kBatch = 16;
  struct Visible {
    const T* voxel;
    glm::vec3 f;  // fractions of the voxel position
    float t;
    f4 w;  // the tent (after gamma) per lane
  };
  Visible batch[kBatch];
  unsigned occupied = 0xfu;
  i4 live = m.liveLanes[0];
  float blockEndK = 0.0f;  // samples before it lie in the block last looked up
  bool ended = false;      // the ray has left the volume
  // The walk through the blocks: the block holding the ray's entry, the ray
  // parameter at its next face along each axis, and per block after.
  bool started = false;
  std::array<std::ptrdiff_t, 3> cell{}, cellStep{};
  glm::vec3 tNext(0.0f), tDelta(0.0f);
  if (frame.skipping) {
    const glm::vec3 entry = tcOrigin + tNear * tcDir;
    for (int a = 0; a < 3; ++a) {
      const float at = std::floor(entry[a] / blockSize[a]);
      cell[a] = std::clamp(static_cast<std::ptrdiff_t>(at), std::ptrdiff_t{0},
                           static_cast<std::ptrdiff_t>(m.grid[a]) - 1);
      cellStep[a] = tcDir[a] > 0.0f ? 1 : -1;
      const float face = static_cast<float>(cell[a] + (tcDir[a] > 0.0f ? 1 : 0)) * blockSize[a];
      const float inf = std::numeric_limits<float>::infinity();
      // A ray parallel to the faces never crosses them (and -0 must not
      // count as a direction).
      tNext[a] = tcDir[a] == 0.0f ? inf : (face - tcOrigin[a]) / tcDir[a];
      tDelta[a] = tcDir[a] == 0.0f ? inf : blockSize[a] / std::abs(tcDir[a]);
    }
  }
  float k = 0.0f;
  while (!ended) {
    int count = 0;
    for (; count < kBatch; k += 1.0f) {
      // Blocks are walked in ray order (a 3D DDA); each block's occupancy
      // holds for its samples, and the samples of empty blocks are skipped.
      if (frame.skipping && k >= blockEndK) {
        for (;; started = true) {
          if (started) {  // on to the next block along the ray
            const int a =
                tNext.x < tNext.y ? (tNext.x < tNext.z ? 0 : 2) : (tNext.y < tNext.z ? 1 : 2);
            cell[a] += cellStep[a];
            tNext[a] += tDelta[a];
            if (cell[a] < 0 || cell[a] >= static_cast<std::ptrdiff_t>(m.grid[a]))
              break;
          }
          const float tExit = std::min(tNext.x, std::min(tNext.y, tNext.z));
          blockEndK = std::ceil((tExit - tNear) / step - jitter);  // first sample past it
          if (blockEndK <= k)
            continue;  // no sample of the ray's in this block
          occupied = m.occupancy[(static_cast<std::size_t>(cell[2]) * m.grid[1] +
                                  static_cast<std::size_t>(cell[1])) *
                                     m.grid[0] +
                                 static_cast<std::size_t>(cell[0])];
          if (occupied != 0)
            break;
          k = blockEndK;
        }
        if (k >= blockEndK) {  // the walk left the grid
          ended = true;
          break;
        }
      }
      const float t = tNear + (k + jitter) * step;
      if (t > tFar) {
        ended = true;
        break;
      }
      const glm::vec3 tc = tcOrigin + t * tcDir;
      // Voxel position, voxel centres at integers; the border holds the edge.
      // Clamped against rounding at the faces (tc is in [0, 1] up to it).
      const glm::vec3 u = glm::clamp(tc * n - 0.5f, glm::vec3(-0.5f), n - 0.5f);
      const glm::vec3 fl = glm::floor(u);
      const std::ptrdiff_t ix = static_cast<std::ptrdiff_t>(fl.x) + border;
      const std::ptrdiff_t iy = static_cast<std::ptrdiff_t>(fl.y) + border;
      const std::ptrdiff_t iz = static_cast<std::ptrdiff_t>(fl.z) + border;
      unsigned pairBits = occupied;
      if (frame.skipping) {
        pairBits &=
            m.pairOccupancy[((iz >> 1) * static_cast<std::ptrdiff_t>(m.pairGrid[1]) + (iy >> 1)) *
                                static_cast<std::ptrdiff_t>(m.pairGrid[0]) +
                            (ix >> 1)];
        if (pairBits == 0)
          continue;  // no channel reaches its low threshold around this sample
      }
      const T* voxel = base + ix * static_cast<std::ptrdiff_t>(kLanes) + iy * sy + iz * sz;
      Neighbourhood<T> nb(voxel, sy, sz, u - fl);
      const f4 v = nb.value() * m.scale + m.bias;
      const i4 present = simd::laneMask(pairBits);
      const i4 inWindow = present & (v >= m.low) & (v <= m.high);
      if (m.anyMip)
        st.maxValue = simd::select(m.mip & inWindow, simd::max(st.maxValue, v), st.maxValue);
      // The tent, then gamma.
      const f4 rise = (v - m.low) * m.riseInv + m.riseOne;
      const f4 fall = (m.high - v) * m.fallInv + m.fallOne;
      f4 w = simd::clamp01(simd::select(v <= m.offset, rise, fall));
      w = simd::select(m.composited & live & inWindow, w, splat(0.0f));
      if (m.anyGamma)
        w = simd::pow01(w, m.gammaInv);
      batch[count] = Visible{voxel, u - fl, t, w};
      count += simd::any(w > splat(0.0f)) ? 1 : 0;
    }

    for (int i = 0; i < count; ++i) {
      const Visible& s = batch[i];
      const f4 w = s.w;
      const i4 visible = w > splat(0.0f);
      f4 gx = splat(0.0f), gy = splat(0.0f), gz = splat(0.0f);
      const bool needGradient = simd::any(visible & (m.shade | m.boundary));
      if (needGradient) {
        Neighbourhood<T> nb(s.voxel, sy, sz, s.f);
        nb.value();
        nb.gradient(gx, gy, gz);
        gx *= m.gradX;
        gy *= m.gradY;
        gz *= m.gradZ;
      }
      const f4 len2 = gx * gx + gy * gy + gz * gz;
      const f4 len = needGradient ? simd::sqrt(len2) : splat(0.0f);
      f4 bw = splat(1.0f);
      if (m.anyBoundary) {
        const f4 e =
            simd::clamp01((len * g.minSpacing - m.boundaryLo) / (m.boundaryHi - m.boundaryLo));
        bw = simd::select(m.boundary, e * e * (3.0f - 2.0f * e), bw);
      }
      // The opacity correction and the highlight: two pows, in one go.
      const f4 transmitted = splat(1.0f) - simd::clamp01(m.alpha * w * bw);
      f4 kept = splat(1.0f), spec = splat(0.0f), ndl = splat(0.0f);
      const i4 flat = len <= splat(1e-8f);
      if (m.anyShade) {
        const f4 safeLen = simd::select(flat, splat(1.0f), len);
        ndl = gx * toEyeX + gy * toEyeY + gz * toEyeZ;
        ndl = simd::select(ndl < splat(0.0f), -ndl, ndl) / safeLen;
        simd::pow01(transmitted, exponent, simd::min(ndl, splat(1.0f)), m.shininess, kept, spec);
      } else {
        kept = simd::pow01(transmitted, exponent);
      }
      const f4 alpha = simd::select(visible, splat(1.0f) - kept, splat(0.0f));
      f4 light = splat(1.0f);
      if (m.anyShade) {
        const f4 lit = simd::select(flat, m.ambient + m.diffuse,
                                    m.ambient + m.diffuse * ndl + m.specular * spec);
        light = simd::select(m.shade, lit, light);
      }
      const f4 tint = w * light;
      f4 cr = m.red * tint, cg = m.green * tint, cb = m.blue * tint;
      if (view.depthCue) {
        const glm::vec3 pos = origin + s.t * dir;
        const float depth = -glm::dot(frame.viewDepthRow, glm::vec4(pos, 1.0f));
        const float f =
            std::clamp((depth - g.depthFront) * depthScale, 0.0f, 1.0f) * view.depthCueScale;
        cr += f * (view.background.r - cr);
        cg += f * (view.background.g - cg);
        cb += f * (view.background.b - cb);
      }
      const i4 contributes = alpha > splat(0.0f);
      if (m.anyMixed) {
        const i4 mix = m.mixed & contributes;
        const f4 am = simd::select(mix, alpha, splat(0.0f));
        const float opacitySum = simd::sum(am);
        if (opacitySum > 0.0f && st.mixA <= 0.995f) {
          const f4 keep = splat(1.0f) - am;
          const float transparency = (keep[0] * keep[1]) * (keep[2] * keep[3]);
          const float sampleAlpha = 1.0f - transparency;
          const float weight = (1.0f - st.mixA) * sampleAlpha / opacitySum;
          st.mixR += weight * simd::sum(cr * am);
          st.mixG += weight * simd::sum(cg * am);
          st.mixB += weight * simd::sum(cb * am);
          st.mixA += (1.0f - st.mixA) * sampleAlpha;
        }
      }
      const i4 own = m.independent & contributes & (st.a <= splat(0.995f));
      if (simd::any(own)) {
        const f4 remaining = (splat(1.0f) - st.a) * alpha;
        st.r = simd::select(own, st.r + remaining * cr, st.r);
        st.g = simd::select(own, st.g + remaining * cg, st.g);
        st.b = simd::select(own, st.b + remaining * cb, st.b);
        st.a = simd::select(own, st.a + remaining, st.a);
      }
      const unsigned opaque = st.opaqueSlots(m);
      if (m.finished[opaque])
        return st;
      live = m.liveLanes[opaque];
    }
  }
  return st;
}

// The ray loop compiled twice: for the baseline instruction set, and where
// the processor has them, for AVX2 and FMA (about 15 % faster).
using CastFn = RayState (*)(const Frame&, const MarchSetup&, std::size_t, std::size_t);

template <typename T>
RayState castRayBaseline(const Frame& frame, const MarchSetup& m, std::size_t px, std::size_t py) {
  return castRay<T>(frame, m, px, py);
}

#if defined(__x86_64__)
template <typename T>
__attribute__((target("arch=x86-64-v3"))) RayState castRayAvx2(const Frame& frame,
                                                               const MarchSetup& m, std::size_t px,
                                                               std::size_t py) {
  return castRay<T>(frame, m, px, py);
}
#endif

CastFn castFunction(VoxelType type) {
  return visitVoxelType(type, [](auto tag) -> CastFn {
    using T = decltype(tag);
#if defined(__x86_64__)
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"))
      return &castRayAvx2<T>;
#endif
    return &castRayBaseline<T>;
  });
}

}  // namespace

struct CpuRayCaster::Impl {
  CpuRayCasterOptions options;
  VolumeCache<MarchVolume> cache;
  std::uint64_t frame = 0;

  // Lane bits per voxel-cell pair, by what they depend on.
  struct PairEntry {
    std::vector<std::uint8_t> bits;
    std::uint64_t lastFrame = 0;
    std::chrono::steady_clock::time_point lastUse;
  };
  std::map<std::vector<double>, PairEntry> pairCache;

  const std::vector<std::uint8_t>& pairOccupancy(const FrameRequest& request, const March& march,
                                                 const MarchVolume& volume,
                                                 const MarchSetup& setup) {
    std::vector<double> key = {static_cast<double>(reinterpret_cast<std::uintptr_t>(&volume))};
    for (std::size_t k = 0; k < kLanes; ++k)
      key.insert(key.end(), {setup.scale[k], setup.bias[k], setup.low[k]});
    for (std::size_t c : march.channels) {
      key.insert(key.end(), {static_cast<double>(c),
                             static_cast<double>(request.channels[c].volume->version())});
    }
    PairEntry& entry = pairCache[key];
    entry.lastFrame = frame;
    entry.lastUse = std::chrono::steady_clock::now();
    if (!entry.bits.empty())
      return entry.bits;
    unsigned lanes = 0;
    for (std::size_t c : march.channels)
      lanes |= 1u << (c % kLanes);
    const auto& grid = volume.pairGrid();
    entry.bits.resize(grid[0] * grid[1] * grid[2]);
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
          entry.bits[i] = static_cast<std::uint8_t>(bits & lanes);
        }
      });
    });
    return entry.bits;
  }

  const MarchVolume& volumeFor(const std::vector<const Volume*>& volumes) {
    return cache.get(volumes, frame, [&] { return std::make_unique<MarchVolume>(volumes); });
  }

  void evictUnused() {
    cache.evict(frame);
    // Transfer functions change every frame while a slider moves: keep the
    // last frames' (several views may take turns) and the last second's.
    const auto now = std::chrono::steady_clock::now();
    for (auto it = pairCache.begin(); it != pairCache.end();) {
      const bool old =
          frame - it->second.lastFrame > 4 && now - it->second.lastUse > std::chrono::seconds(1);
      it = old ? pairCache.erase(it) : std::next(it);
    }
  }
};

CpuRayCaster::CpuRayCaster(CpuRayCasterOptions options) : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
}

CpuRayCaster::~CpuRayCaster() = default;

void CpuRayCaster::clearCache() {
  impl_->cache.clear();
  impl_->pairCache.clear();
}

Image CpuRayCaster::render(const FrameRequest& request) {
  checkRequest(request);
  Impl& impl = *impl_;
  ++impl.frame;
  impl.evictUnused();
  Frame frame;
  frame.request = &request;
  frame.geo = makeRayGeometry(request);
  frame.viewDepthRow = glm::vec4(frame.geo.view[0][2], frame.geo.view[1][2], frame.geo.view[2][2],
                                 frame.geo.view[3][2]);
  frame.region = drawnRegion(request);
  frame.skipping = impl.options.emptySpaceSkipping;
  const std::size_t W = frame.region.width, H = frame.region.height;
  const std::vector<RenderPass> passes = planPasses(request);
  std::vector<glm::vec4> accum(W * H, glm::vec4(0.0f));
  if (passes.empty())
    return finishFrame(accum, W, H, request.view.background);
  std::vector<March> marches;
  std::vector<SlotBlend> blends;
  planMarches(request, passes, marches, blends);

  // The request's channels, four to a copy, visible or not (so hiding a
  // channel does not rebuild copies).
  std::vector<std::vector<const Volume*>> groups((request.channels.size() + kLanes - 1) / kLanes);
  for (std::size_t c = 0; c < request.channels.size(); ++c)
    groups[c / kLanes].push_back(request.channels[c].volume);
  std::vector<MarchSetup> setups;
  std::vector<std::vector<std::uint8_t>> occupancy(marches.size());
  for (std::size_t i = 0; i < marches.size(); ++i) {
    const March& march = marches[i];
    const MarchVolume& volume = impl.volumeFor(groups[march.texture]);
    setups.push_back(setupMarch(request, blends, i, march, volume, frame.geo));
    // Occupancy by lane (component), not by march channel.
    std::vector<const BlockRanges*> ranges;
    for (std::size_t c : march.channels)
      ranges.push_back(&volume.blockRanges(c % kLanes));
    const std::vector<std::uint8_t> byChannel = marchOccupancy(request, march, ranges);
    std::vector<std::uint8_t>& byLane = occupancy[i];
    byLane.assign(byChannel.size(), 0);
    for (std::size_t b = 0; b < byChannel.size(); ++b) {
      unsigned bits = 0;
      for (std::size_t j = 0; j < march.channels.size(); ++j) {
        if (byChannel[b] & (1u << j))
          bits |= 1u << (march.channels[j] % kLanes);
      }
      byLane[b] = static_cast<std::uint8_t>(bits);
    }
    setups.back().occupancy = byLane.data();
    setups.back().cast = castFunction(volume.type());
    setups.back().pairOccupancy = impl.pairOccupancy(request, march, volume, setups.back()).data();
    setups.back().pairGrid = volume.pairGrid();
    setups.back().grid = ranges[0]->grid;
  }
  const std::size_t slotCount =
      marches.back().slotBase + static_cast<std::size_t>(marches.back().slotCount);

  // Tiles of the region, so that neighbouring rays (which read neighbouring
  // voxels) run together on one thread and share its cache.
  constexpr std::size_t kTile = 32;
  const std::size_t tilesX = (W + kTile - 1) / kTile, tilesY = (H + kTile - 1) / kTile;
  parallelFor(0, tilesX * tilesY, impl.options.threads, [&](std::size_t tile) {
    const std::size_t x0 = tile % tilesX * kTile, y0 = tile / tilesX * kTile;
    const std::size_t x1 = std::min(x0 + kTile, W), y1 = std::min(y0 + kTile, H);
    std::vector<glm::vec4> slots(slotCount);
    for (std::size_t y = y0; y < y1; ++y) {
      for (std::size_t x = x0; x < x1; ++x) {
        const std::size_t px = frame.region.x + x, py = frame.region.y + y;
        for (const MarchSetup& m : setups) {
          const RayState st = m.cast(frame, m, px, py);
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
        // The slots into the frame, in blend order (blend.comp).
        glm::vec4 dst(0.0f);
        for (const SlotBlend& sb : blends) {
          glm::vec4 src = slots[marches[sb.march].slotBase + static_cast<std::size_t>(sb.slot)];
          if (sb.mip) {
            const float maxValue = src.r;
            src = glm::vec4(0.0f);
            const shader::ChannelTf tf = channelTf(request.channels[sb.channel].settings);
            if (maxValue >= tf.low) {
              const float w = shader::tentWeight(maxValue, tf);
              src = glm::vec4(tf.color * w, std::clamp(tf.alpha * w, 0.0f, 1.0f));
            }
          }
          if (sb.add)
            dst = glm::vec4(glm::vec3(dst) + glm::vec3(src), std::min(dst.a + src.a, 1.0f));
          else
            dst = src + (1.0f - src.a) * dst;
        }
        accum[y * W + x] = dst;
      }
    }
  });
  return finishFrame(accum, W, H, request.view.background);
}

}  // namespace fluxel

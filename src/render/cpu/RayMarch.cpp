#include "render/cpu/RayMarch.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

#include "render/BlockRanges.h"

namespace fluxel::march {

namespace {

using simd::f8;
using simd::i8;
using simd::splat8;

// Trilinear interpolation of all lanes at voxel position u (voxel centres
// at integers), and, when asked, the central differences there: the
// trilinear interpolation of the voxels' central differences, which equals
// the difference of two interpolated samples a voxel apart as the GL
// renderer computes it. `p` points at voxel floor(u) of the padded copy.
// The work runs on pairs of voxels along x, eight floats (both voxels' four
// lanes) at a time: the four rows of the cell, interpolated along y and z
// together, then the pair along x. The value reads four pairs; the
// gradient twelve more (the rows' neighbours a voxel away along x, and the
// rows a voxel beyond the cell along y and z).
// The instruction set a ray loop is compiled for.
enum class Isa { baseline, avx2 };

template <typename T, Isa isa>
struct Neighbourhood {
  using f8 = simd::f8;
  const T* p;
  std::ptrdiff_t sy, sz;
  f4 fx;
  f8 fy, fz;
  f8 pairs[4];  // voxels (x0, x1) of rows (y0, z0), (y1, z0), (y0, z1), (y1, z1)

  FLUXEL_INLINE Neighbourhood(const T* voxel, std::ptrdiff_t strideY, std::ptrdiff_t strideZ,
                              glm::vec3 f)
      : p(voxel),
        sy(strideY),
        sz(strideZ),
        fx(splat(f.x)),
        fy(simd::splat8(f.y)),
        fz(simd::splat8(f.z)) {}

  // Voxels (x0 + dx, x0 + dx + 1) of row (y0 + dy, z0 + dz).
  FLUXEL_INLINE f8 pair(std::ptrdiff_t dx, std::ptrdiff_t dy, std::ptrdiff_t dz) const {
    const T* at = p + dx * static_cast<std::ptrdiff_t>(kLanes) + dy * sy + dz * sz;
    if constexpr (isa == Isa::avx2)
      return simd::load8Avx2(at);
    return simd::load8(at);
  }
  template <typename V>
  FLUXEL_INLINE static V lerp(V a, V b, V t) {
    return a + t * (b - a);
  }
  // A pair's two voxels interpolated along x.
  FLUXEL_INLINE f4 alongX(f8 v) const { return lerp(simd::low(v), simd::high(v), fx); }

  FLUXEL_INLINE f4 value() {
#pragma GCC unroll 4
    for (int r = 0; r < 4; ++r)
      pairs[r] = pair(0, r & 1, r >> 1);
    return alongX(lerp(lerp(pairs[0], pairs[1], fy), lerp(pairs[2], pairs[3], fy), fz));
  }

  // After value().
  FLUXEL_INLINE void gradient(f4& gx, f4& gy, f4& gz) const {
    // Along x: voxel x0's difference is v(x0 + 1) - v(x0 - 1), x1's is
    // v(x0 + 2) - v(x0): the pair one voxel on less the pair one voxel back.
    f8 dx[4];
#pragma GCC unroll 4
    for (int r = 0; r < 4; ++r)
      dx[r] = pair(1, r & 1, r >> 1) - pair(-1, r & 1, r >> 1);
    gx = alongX(lerp(lerp(dx[0], dx[1], fy), lerp(dx[2], dx[3], fy), fz));
    // Along y, per z row: y0's difference is v(y1) - v(y0 - 1), y1's is
    // v(y0 + 2) - v(y0).
    const f8 dy0 = lerp(pairs[1] - pair(0, -1, 0), pair(0, 2, 0) - pairs[0], fy);
    const f8 dy1 = lerp(pairs[3] - pair(0, -1, 1), pair(0, 2, 1) - pairs[2], fy);
    gy = alongX(lerp(dy0, dy1, fz));
    // Along z, per y row.
    const f8 dz0 = lerp(pairs[2] - pair(0, 0, -1), pair(0, 0, 2) - pairs[0], fz);
    const f8 dz1 = lerp(pairs[3] - pair(0, 1, -1), pair(0, 1, 2) - pairs[1], fz);
    gz = alongX(lerp(dz0, dz1, fy));
  }
};

// One ray of one march, as the GL shader's main() for a single brick.
template <typename T, Isa isa>
FLUXEL_INLINE RayState castRay(const MarchFrame& frame, const MarchSetup& m, std::size_t px,
                               std::size_t py, float tBegin, float tEnd) {
  RayState st;
  const RayGeometry& g = frame.geo;
  const FrameRequest& request = *frame.request;
  const glm::vec2 ndc(
      (static_cast<float>(px) + 0.5f) / static_cast<float>(request.width) * 2.0f - 1.0f,
      1.0f - (static_cast<float>(py) + 0.5f) / static_cast<float>(request.height) * 2.0f);
  // The pixel's points on the near and far planes: the inverse
  // view-projection of (ndc, -1, 1) and (ndc, 1, 1), written out (glm's
  // matrix product is not inlined here, and it costs a preview's short rays
  // a few per cent).
  const glm::mat4& ivp = g.inverseViewProjection;
  float p0[4], p1[4];
  for (int r = 0; r < 4; ++r) {
    const float inPlane = ivp[0][r] * ndc.x + ivp[1][r] * ndc.y + ivp[3][r];
    p0[r] = inPlane - ivp[2][r];
    p1[r] = inPlane + ivp[2][r];
  }
  const glm::vec3 origin = glm::vec3(p0[0], p0[1], p0[2]) / p0[3];
  const glm::vec3 dir = glm::normalize(glm::vec3(p1[0], p1[1], p1[2]) / p1[3] - origin);
  const glm::vec3 invDir = 1.0f / dir;
  const glm::vec3 half = g.halfSize;
  const glm::vec3 t0 = (-half - origin) * invDir, t1 = (half - origin) * invDir;
  const glm::vec3 lo = glm::min(t0, t1), hi = glm::max(t0, t1);
  const float tNear = std::max(std::max(lo.x, std::max(lo.y, lo.z)), 0.0f);
  const float tFar = std::min(hi.x, std::min(hi.y, hi.z));
  if (tFar <= tNear)
    return st;

  const float step = shader::voxelStep(dir, g.spacing) / m.sampleRate;
  const float invStep = 1.0f / step;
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
  constexpr int kGroup = 8;
  const unsigned compositedBits = simd::bits(m.composited);
  const f8 exponent = simd::splat8(step / g.opacitySpacing);
  // The depth of the sample at t: a linear function of t.
  const float depthAtOrigin = -glm::dot(frame.viewDepthRow, glm::vec4(origin, 1.0f));
  const float depthPerT = -glm::dot(glm::vec3(frame.viewDepthRow), dir);
  // Per lane: the colour composited into its own slot, eight samples a
  // register, and what the slot lets through; the same for the mixed slot.
  f8 red[kLanes], green[kLanes], blue[kLanes];
  for (std::size_t k = 0; k < kLanes; ++k)
    red[k] = green[k] = blue[k] = splat8(0.0f);
  float keep[kLanes] = {1.0f, 1.0f, 1.0f, 1.0f};
  f8 mixR = splat8(0.0f), mixG = splat8(0.0f), mixB = splat8(0.0f);
  float mixTransparency = 1.0f;
  // The ray's opacities from those, after each eight (for early
  // termination), and its colours, once it ends.
  auto settleOpacity = [&] {
    for (std::size_t k = 0; k < kLanes; ++k)
      if (m.independent[k])
        st.a[k] = 1.0f - keep[k];
    st.mixA = 1.0f - mixTransparency;
  };
  auto settle = [&] {
    settleOpacity();
    for (std::size_t k = 0; k < kLanes; ++k) {
      if (!m.independent[k])
        continue;
      st.r[k] = simd::sum(red[k]);
      st.g[k] = simd::sum(green[k]);
      st.b[k] = simd::sum(blue[k]);
    }
    st.mixR = simd::sum(mixR);
    st.mixG = simd::sum(mixG);
    st.mixB = simd::sum(mixB);
  };
  unsigned occupied = 0xfu;
  i4 live = m.liveLanes[0];
  float blockEndK = 0.0f;  // samples before it lie in the block last looked up
  bool ended = false;      // the ray has left the volume
  // The walk through the blocks: the block holding the ray's entry, the ray
  // parameter at its next face along each axis, and per block after.
  // Scalars rather than arrays indexed by axis, so that they stay in
  // registers: the block's index in the occupancy grid, the ray parameter
  // at the next face along each axis, the parameter between faces, the
  // index step across a face, and the blocks left before the walk leaves
  // the grid along each axis.
  bool started = false;
  std::ptrdiff_t cellIndex = 0, indexStepX = 0, indexStepY = 0, indexStepZ = 0;
  std::ptrdiff_t leftX = 0, leftY = 0, leftZ = 0;
  float tNextX = 0, tNextY = 0, tNextZ = 0, tDeltaX = 0, tDeltaY = 0, tDeltaZ = 0;
  if (frame.skipping) {
    // The walk starts where this part of the ray does.
    const glm::vec3 entry = tcOrigin + std::max(tNear, std::min(tBegin, tFar)) * tcDir;
    const float inf = std::numeric_limits<float>::infinity();
    std::ptrdiff_t stride = 1;
    auto axis = [&](int a, float& next, float& delta, std::ptrdiff_t& indexStep,
                    std::ptrdiff_t& left) {
      const auto cells = static_cast<std::ptrdiff_t>(m.grid[static_cast<std::size_t>(a)]);
      const float at = std::floor(entry[a] / blockSize[a]);
      const std::ptrdiff_t cell =
          std::clamp(static_cast<std::ptrdiff_t>(at), std::ptrdiff_t{0}, cells - 1);
      const bool up = tcDir[a] > 0.0f;
      const float face = static_cast<float>(cell + (up ? 1 : 0)) * blockSize[a];
      // A ray parallel to the faces never crosses them (and -0 must not
      // count as a direction).
      next = tcDir[a] == 0.0f ? inf : (face - tcOrigin[a]) / tcDir[a];
      delta = tcDir[a] == 0.0f ? inf : blockSize[a] / std::abs(tcDir[a]);
      indexStep = up ? stride : -stride;
      left = up ? cells - 1 - cell : cell;
      cellIndex += cell * stride;
      stride *= cells;
    };
    axis(0, tNextX, tDeltaX, indexStepX, leftX);
    axis(1, tNextY, tDeltaY, indexStepY, leftY);
    axis(2, tNextZ, tDeltaZ, indexStepZ, leftZ);
  }
  // A part of the ray between mesh surfaces starts at its first sample.
  float k = tBegin > tNear ? std::max(std::ceil((tBegin - tNear) / step - jitter), 0.0f) : 0.0f;
  while (!ended) {
    int count = 0;
    for (; count < kBatch; k += 1.0f) {
      // Blocks are walked in ray order (a 3D DDA); each block's occupancy
      // holds for its samples, and the samples of empty blocks are skipped.
      if (frame.skipping && k >= blockEndK) {
        for (;; started = true) {
          if (started) {  // on to the next block along the ray
            if (tNextX < tNextY && tNextX < tNextZ) {
              if (leftX-- == 0)
                break;
              cellIndex += indexStepX;
              tNextX += tDeltaX;
            } else if (tNextY < tNextZ) {
              if (leftY-- == 0)
                break;
              cellIndex += indexStepY;
              tNextY += tDeltaY;
            } else {
              if (leftZ-- == 0)
                break;
              cellIndex += indexStepZ;
              tNextZ += tDeltaZ;
            }
          }
          const float tExit = std::min(tNextX, std::min(tNextY, tNextZ));
          blockEndK = std::ceil((tExit - tNear) * invStep - jitter);  // first sample past it
          if (blockEndK <= k)
            continue;  // no sample of the ray's in this block
          occupied = m.occupancy[cellIndex];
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
      if (t > tFar || t >= tEnd) {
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
      ++st.samples;
      Neighbourhood<T, isa> nb(voxel, sy, sz, u - fl);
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

    // The visible samples shaded and composited eight at a time, lanes
    // turned around: register k of a group holds channel k of its eight
    // samples, so that the tent's opacity, the light and the colours take
    // one instruction for eight samples of a channel rather than one for
    // the four channels of a sample. Front to back order is kept by
    // prefix products of the transparencies within the group.
    for (int first = 0; first < count; first += kGroup) {
      const int inGroup = std::min(kGroup, count - first);
      f4 w4[kGroup], gx4[kGroup], gy4[kGroup], gz4[kGroup];
      float tOf[kGroup];
      for (int i = 0; i < kGroup; ++i) {
        const Visible& s = batch[first + std::min(i, inGroup - 1)];
        const bool real = i < inGroup;
        w4[i] = real ? s.w : splat(0.0f);
        tOf[i] = s.t;
        gx4[i] = gy4[i] = gz4[i] = splat(0.0f);
        if (real && simd::any((s.w > splat(0.0f)) & (m.shade | m.boundary))) {
          ++st.shaded;
          Neighbourhood<T, isa> nb(s.voxel, sy, sz, s.f);
          nb.value();
          nb.gradient(gx4[i], gy4[i], gz4[i]);
        }
      }
      f8 W[kLanes], GX[kLanes], GY[kLanes], GZ[kLanes];
      simd::transpose(w4, W);
      simd::transpose(gx4, GX);
      simd::transpose(gy4, GY);
      simd::transpose(gz4, GZ);
      f8 cue = splat8(0.0f);
      if (view.depthCue) {
        f8 t8;
        std::memcpy(&t8, tOf, sizeof t8);
        cue = simd::clamp01((splat8(depthAtOrigin) + t8 * depthPerT - g.depthFront) * depthScale) *
              view.depthCueScale;
      }
      // The mixed slot's sums over its lanes, per sample.
      f8 mixSum = splat8(0.0f), mixKeep = splat8(1.0f);
      f8 mixRed = splat8(0.0f), mixGreen = splat8(0.0f), mixBlue = splat8(0.0f);
      for (unsigned left = compositedBits; left != 0; left &= left - 1) {
        const int c = std::countr_zero(left);
        const f8 w = W[c];
        const i8 visible = w > 0.0f;
        const bool shaded = m.shade[c] != 0, bounded = m.boundary[c] != 0;
        f8 gx = GX[c] * m.gradX[c], gy = GY[c] * m.gradY[c], gz = GZ[c] * m.gradZ[c];
        const f8 len = shaded || bounded ? simd::sqrt(gx * gx + gy * gy + gz * gz) : splat8(0.0f);
        f8 bw = splat8(1.0f);
        if (bounded) {
          const f8 e = simd::clamp01((len * g.minSpacing - m.boundaryLo[c]) /
                                     (m.boundaryHi[c] - m.boundaryLo[c]));
          bw = e * e * (3.0f - 2.0f * e);
        }
        const f8 transmitted = 1.0f - simd::clamp01(m.alpha[c] * w * bw);
        f8 kept, light = splat8(1.0f);
        if (shaded) {
          // The opacity correction and the highlight: two pows, in one go.
          const i8 flat = len <= 1e-8f;
          const f8 safeLen = flat ? splat8(1.0f) : len;
          f8 ndl = gx * -dir.x + gy * -dir.y + gz * -dir.z;
          ndl = (ndl < 0.0f ? -ndl : ndl) / safeLen;
          f8 spec;
          simd::pow01(transmitted, exponent, simd::min(ndl, splat8(1.0f)), splat8(m.shininess[c]),
                      kept, spec);
          light = flat ? splat8(m.ambient[c] + m.diffuse[c])
                       : m.ambient[c] + m.diffuse[c] * ndl + m.specular[c] * spec;
        } else {
          kept = simd::pow01(transmitted, exponent);
        }
        const f8 alpha = visible ? 1.0f - kept : splat8(0.0f);
        const f8 tint = w * light;
        f8 cr = m.red[c] * tint, cg = m.green[c] * tint, cb = m.blue[c] * tint;
        if (view.depthCue) {
          cr += cue * (view.background.r - cr);
          cg += cue * (view.background.g - cg);
          cb += cue * (view.background.b - cb);
        }
        if (m.mixed[c]) {
          mixSum += alpha;
          mixKeep *= 1.0f - alpha;
          mixRed += cr * alpha;
          mixGreen += cg * alpha;
          mixBlue += cb * alpha;
        } else {
          // This lane's own slot: what reaches each sample is the lane's
          // transparency times the group's before it, while the slot is
          // not yet opaque.
          const f8 reach = simd::productBefore(1.0f - alpha) * keep[c];
          const i8 own = reach >= 0.005f;
          const f8 add = own ? reach * alpha : splat8(0.0f);
          red[c] += add * cr;
          green[c] += add * cg;
          blue[c] += add * cb;
          keep[c] = std::min(keep[c], simd::minimum(own ? reach * (1.0f - alpha) : splat8(1.0f)));
        }
      }
      if (m.anyMixed) {
        const f8 sampleAlpha = 1.0f - mixKeep;
        const f8 reach = simd::productBefore(mixKeep) * mixTransparency;
        const i8 own = (reach >= 0.005f) & (mixSum > 0.0f);
        const f8 weight = own ? reach * sampleAlpha / (own ? mixSum : splat8(1.0f)) : splat8(0.0f);
        mixR += weight * mixRed;
        mixG += weight * mixGreen;
        mixB += weight * mixBlue;
        mixTransparency =
            std::min(mixTransparency, simd::minimum(own ? reach * mixKeep : splat8(1.0f)));
      }
      settleOpacity();
      const unsigned opaque = st.opaqueSlots(m);
      if (m.finished[opaque]) {
        settle();
        return st;
      }
      live = m.liveLanes[opaque];
    }
  }
  settle();
  return st;
}

// The ray loop compiled twice: for the baseline instruction set, and for
// AVX2 with FMA.

template <typename T>
RayState castRayBaseline(const MarchFrame& frame, const MarchSetup& m, std::size_t px,
                         std::size_t py, float tBegin, float tEnd) {
  return castRay<T, Isa::baseline>(frame, m, px, py, tBegin, tEnd);
}

#if defined(__x86_64__)
template <typename T>
__attribute__((target("arch=x86-64-v3"))) RayState castRayAvx2(const MarchFrame& frame,
                                                               const MarchSetup& m, std::size_t px,
                                                               std::size_t py, float tBegin,
                                                               float tEnd) {
  return castRay<T, Isa::avx2>(frame, m, px, py, tBegin, tEnd);
}
#endif

}  // namespace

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

}  // namespace fluxel::march

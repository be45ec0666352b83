#include "render/CpuRenderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <span>
#include <vector>

#include "core/Parallel.h"
#include "render/MeshScene.h"
#include "render/PassPlan.h"
#include "render/RayGeometry.h"

namespace fluxel {

namespace {

using glm::vec3;
using glm::vec4;

// Trilinear sampling with texel centres at (i + 0.5) / n and clamped edges,
// as GL_LINEAR with GL_CLAMP_TO_EDGE does; returns the stored value
// normalized like a texture (unsigned integers to [0, 1]).
class Sampler {
 public:
  explicit Sampler(const Volume& v) : volume_(v) {
    const Extent e = v.extent();
    n_ = {e.x, e.y, e.z};
    norm_ = v.type() == VoxelType::UInt8    ? 1.0f / 255.0f
            : v.type() == VoxelType::UInt16 ? 1.0f / 65535.0f
                                            : 1.0f;
  }

  float operator()(vec3 tc) const {
    float f[3];
    std::size_t i0[3], i1[3];
    for (int a = 0; a < 3; ++a) {
      const float u =
          std::clamp(tc[a] * static_cast<float>(n_[a]) - 0.5f, 0.0f, static_cast<float>(n_[a] - 1));
      const float fl = std::floor(u);
      f[a] = u - fl;
      i0[a] = static_cast<std::size_t>(fl);
      i1[a] = std::min(i0[a] + 1, n_[a] - 1);
    }
    auto at = [&](std::size_t x, std::size_t y, std::size_t z) {
      return static_cast<float>(volume_.valueAt(x, y, z));
    };
    const float c00 = glm::mix(at(i0[0], i0[1], i0[2]), at(i1[0], i0[1], i0[2]), f[0]);
    const float c10 = glm::mix(at(i0[0], i1[1], i0[2]), at(i1[0], i1[1], i0[2]), f[0]);
    const float c01 = glm::mix(at(i0[0], i0[1], i1[2]), at(i1[0], i0[1], i1[2]), f[0]);
    const float c11 = glm::mix(at(i0[0], i1[1], i1[2]), at(i1[0], i1[1], i1[2]), f[0]);
    return glm::mix(glm::mix(c00, c10, f[1]), glm::mix(c01, c11, f[1]), f[2]) * norm_;
  }

 private:
  const Volume& volume_;
  std::array<std::size_t, 3> n_{};
  float norm_;
};

struct PassChannel {
  Sampler sampler;
  ValueMap map;
  shader::ChannelTf tf;
  float mipValue(vec3 tc) const { return sampler(tc) * map.scale + map.bias; }
};

bool intersectBox(vec3 origin, vec3 dir, vec3 half, float& tNear, float& tFar) {
  const vec3 inv = 1.0f / dir;
  const vec3 t0 = (-half - origin) * inv;
  const vec3 t1 = (half - origin) * inv;
  const vec3 lo = glm::min(t0, t1), hi = glm::max(t0, t1);
  tNear = std::max({lo.x, lo.y, lo.z, 0.0f});
  tFar = std::min({hi.x, hi.y, hi.z});
  return tFar > tNear;
}

struct Context {
  const FrameRequest& request;
  const RayGeometry& geo;
};

// The samples of one pass along the part [tBegin, tEnd) of a ray: the
// volume between two mesh surfaces (the whole ray without meshes).
vec4 castRay(const Context& ctx, const RenderPass& pass, std::vector<PassChannel>& channels,
             std::size_t px, std::size_t py, float tBegin, float tEnd) {
  const RayGeometry& g = ctx.geo;
  const PixelRay ray = pixelRay(g, ctx.request, px, py);
  const vec3 origin = ray.origin, dir = ray.dir;
  float tNear = 0, tFar = 0;
  if (!intersectBox(origin, dir, g.halfSize, tNear, tFar))
    return vec4(0.0f);

  const float step = shader::voxelStep(dir, g.spacing) / pass.sampleRate;
  const float exponent = step / g.opacitySpacing;
  const float jitter = ctx.request.jitter ? shader::pixelJitter(static_cast<shader::uint>(px),
                                                                static_cast<shader::uint>(py),
                                                                ctx.request.frameIndex)
                                          : 0.5f;
  const vec3 texStep = 1.0f / g.extent;
  const glm::vec4 viewRow(g.view[0][2], g.view[1][2], g.view[2][2], g.view[3][2]);
  const ViewSettings& view = ctx.request.view;

  vec3 color(0.0f);
  float alpha = 0.0f;
  float maxValue = -1.0f;
  const float k0 =
      tBegin > tNear ? std::max(std::ceil((tBegin - tNear) / step - jitter), 0.0f) : 0.0f;
  for (float k = k0;; k += 1.0f) {
    const float t = tNear + (k + jitter) * step;
    if (t > tFar || t >= tEnd)
      break;
    const vec3 p = origin + t * dir;
    const vec3 tc((p.x + g.halfSize.x) / (2.0f * g.halfSize.x),
                  (g.halfSize.y - p.y) / (2.0f * g.halfSize.y),
                  (g.halfSize.z - p.z) / (2.0f * g.halfSize.z));
    if (pass.mip) {
      const PassChannel& c = channels[0];
      const float v = c.mipValue(tc);
      if (v >= c.tf.low && v <= c.tf.high)
        maxValue = std::max(maxValue, v);
      continue;
    }
    vec3 sampleColor(0.0f);
    float opacitySum = 0.0f, transparency = 1.0f;
    for (PassChannel& c : channels) {
      const float v = c.mipValue(tc);
      const float w = shader::tentWeight(v, c.tf);
      if (w <= 0.0f)
        continue;
      auto s = [&](vec3 q) { return c.sampler(q) * c.map.scale; };
      // Gradients cost six samples: only when shading or boundaries need them.
      vec3 grad(0.0f);
      if (c.tf.shading != 0 || c.tf.boundary > 0.0f) {
        grad = vec3(
            (s(tc + vec3(texStep.x, 0, 0)) - s(tc - vec3(texStep.x, 0, 0))) / (2.0f * g.spacing.x),
            -(s(tc + vec3(0, texStep.y, 0)) - s(tc - vec3(0, texStep.y, 0))) / (2.0f * g.spacing.y),
            -(s(tc + vec3(0, 0, texStep.z)) - s(tc - vec3(0, 0, texStep.z))) /
                (2.0f * g.spacing.z));
      }
      const float b = shader::boundaryWeight(glm::length(grad) * g.minSpacing, c.tf);
      const float a = shader::sampleOpacity(w, b, exponent, c.tf);
      if (a <= 0.0f)
        continue;
      vec3 col = shader::shadeColor(c.tf.color * w, grad, dir, c.tf);
      if (view.depthCue) {
        const float depth = -glm::dot(viewRow, vec4(p, 1.0f));
        col = shader::depthCue(col, depth, g.depthFront, g.depthBack, view.depthCueScale,
                               view.background);
      }
      sampleColor += col * a;
      opacitySum += a;
      transparency *= 1.0f - a;
    }
    if (opacitySum <= 0.0f)
      continue;
    const float sampleAlpha = 1.0f - transparency;
    color += (1.0f - alpha) * sampleColor / opacitySum * sampleAlpha;
    alpha += (1.0f - alpha) * sampleAlpha;
    if (alpha > 0.995f)
      break;
  }
  if (pass.mip)
    return shader::mipSample(maxValue, channels[0].tf);
  return vec4(color, alpha);
}

// Every surface the ray meets, exactly (ray-triangle intersections in
// double precision), nearest first. A ray through an edge or a vertex
// meets the triangles there once.
std::vector<SurfaceHit> exactHits(const RayTriangles& tris, const std::vector<FrameMesh>& meshes,
                                  std::span<const std::uint32_t> candidates, const PixelRay& ray,
                                  const Context& ctx) {
  struct Hit {
    double t;
    std::uint32_t mesh;
    vec3 normal;
  };
  std::vector<Hit> hits;
  const glm::dvec3 o(ray.origin), d(ray.dir);
  for (std::uint32_t i : candidates) {
    const auto& tri = tris.triangles[i];
    const glm::dvec3 a(tris.positions[tri[0]]), b(tris.positions[tri[1]]),
        c(tris.positions[tri[2]]);
    const glm::dvec3 e1 = b - a, e2 = c - a, pv = glm::cross(d, e2);
    const double det = glm::dot(e1, pv);
    if (std::abs(det) < 1e-300)
      continue;
    const double inv = 1.0 / det;
    const glm::dvec3 sv = o - a;
    const double u = glm::dot(sv, pv) * inv;
    if (u < 0.0 || u > 1.0)
      continue;
    const glm::dvec3 qv = glm::cross(sv, e1);
    const double v = glm::dot(d, qv) * inv;
    if (v < 0.0 || u + v > 1.0)
      continue;
    const double t = glm::dot(e2, qv) * inv;
    if (t <= 0.0)
      continue;
    vec3 n = static_cast<float>(1.0 - u - v) * tris.normals[tri[0]] +
             static_cast<float>(u) * tris.normals[tri[1]] +
             static_cast<float>(v) * tris.normals[tri[2]];
    if (glm::length(n) <= 1e-8f)
      n = vec3(glm::cross(e1, e2));
    hits.push_back({t, tris.meshOf[i], n});
  }
  std::sort(hits.begin(), hits.end(), [](const Hit& x, const Hit& y) { return x.t < y.t; });
  const double merge = 1e-5 * (ctx.geo.depthBack - ctx.geo.depthFront);
  std::vector<SurfaceHit> out;
  for (std::size_t i = 0; i < hits.size(); ++i) {
    if (i > 0 && hits[i].mesh == hits[i - 1].mesh && hits[i].t - hits[i - 1].t < merge)
      continue;  // the same surface, met on a shared edge
    const float t = static_cast<float>(hits[i].t);
    out.push_back(
        {t, surfaceColor(meshes[hits[i].mesh], hits[i].normal, ray, t, ctx.geo, ctx.request.view)});
  }
  return out;
}

}  // namespace

Image CpuRenderer::draw(const FrameRequest& request) {
  checkRequest(request);
  const RayGeometry geo = makeRayGeometry(request);
  const std::vector<RenderPass> passes = planPasses(request);
  const FrameRequest::Region region = drawnRegion(request);
  const std::size_t W = region.width, H = region.height;
  std::vector<vec4> accum(W * H, vec4(0.0f));
  const Context ctx{request, geo};
  // The reference meets every surface along a ray, however many: the
  // exact answer the peeling renderers approach as their layers grow.
  const std::vector<FrameMesh> meshes = frameMeshes(request);
  const RayTriangles tris = rayTriangles(meshes, geo, request, threads_);
  const ScreenBins bins = binTriangles(tris, region, 16, threads_);
  const float infinity = std::numeric_limits<float>::infinity();

  parallelFor(0, H, threads_, [&](std::size_t y) {
    std::vector<std::vector<PassChannel>> channels(passes.size());
    for (std::size_t p = 0; p < passes.size(); ++p) {
      for (std::size_t c : passes[p].channels) {
        const RenderChannel& rc = request.channels[c];
        channels[p].push_back(
            {Sampler(*rc.volume), valueMap(*rc.volume, rc.settings), channelTf(rc.settings)});
      }
    }
    for (std::size_t x = 0; x < W; ++x) {
      const std::size_t px = region.x + x, py = region.y + y;
      std::vector<SurfaceHit> hits;
      if (!meshes.empty()) {
        hits = exactHits(tris, meshes, bins.bin(y / bins.size * bins.columns + x / bins.size),
                         pixelRay(geo, request, px, py), ctx);
      }
      // The volume between consecutive surfaces, then the surface: front
      // to back. Each part's passes combine as the plan says.
      vec4 dst(0.0f);
      float tBegin = -infinity;
      for (std::size_t s = 0; s <= hits.size(); ++s) {
        const float tEnd = s < hits.size() ? hits[s].t : infinity;
        vec4 part(0.0f);
        for (std::size_t p = 0; p < passes.size(); ++p) {
          const vec4 src = castRay(ctx, passes[p], channels[p], px, py, tBegin, tEnd);
          part = shader::blendPass(part, src, passes[p].blend == PassBlend::Add);
        }
        dst = compositeUnder(dst, part);
        if (s < hits.size())
          dst = compositeUnder(dst, hits[s].color);
        tBegin = tEnd;
      }
      accum[y * W + x] = dst;
    }
  });

  return finishFrame(accum, W, H, request.view.background);
}

}  // namespace fluxel

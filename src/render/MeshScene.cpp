#include "render/MeshScene.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>

#include "core/Parallel.h"
#include "render/shared/ShaderMath.h"

namespace fluxel {

glm::mat4 worldToRay(const FrameRequest& request) {
  const Volume& v = *request.channels.at(0).volume;
  const glm::vec3 spacing(v.spacing());
  const glm::vec3 half = 0.5f * glm::vec3(v.extent().x, v.extent().y, v.extent().z) * spacing;
  // Voxel 0's centre lies half a voxel inside the box's first corner, which
  // is at (-half.x, +half.y, +half.z) in the ray world.
  const glm::vec3 corner = request.gridOrigin - 0.5f * spacing;
  glm::mat4 m(1.0f);
  m[1][1] = -1.0f;
  m[2][2] = -1.0f;
  m[3] = glm::vec4(-corner.x - half.x, corner.y + half.y, corner.z + half.z, 1.0f);
  return m;
}

glm::vec3 screenDragToWorld(const FrameRequest& request, glm::vec3 worldPoint, float dx, float dy) {
  const RayGeometry geo = makeRayGeometry(request);
  const glm::mat4 toRay = worldToRay(request);
  const glm::vec4 clip = geo.viewProjection * toRay * glm::vec4(worldPoint, 1.0f);
  if (!(clip.w > 0.0f))
    return glm::vec3(0.0f);
  // The point moved on the screen, unprojected at its own depth.
  const glm::vec3 ndc = glm::vec3(clip) / clip.w;
  const glm::vec3 moved = ndc + glm::vec3(2.0f * dx / static_cast<float>(request.width),
                                          -2.0f * dy / static_cast<float>(request.height), 0.0f);
  const glm::vec4 back = geo.inverseViewProjection * glm::vec4(moved, 1.0f);
  const glm::vec3 rayTarget = glm::vec3(back) / back.w;
  const glm::vec3 rayPoint = glm::vec3(toRay * glm::vec4(worldPoint, 1.0f));
  // Back to world: the linear part of worldToRay is its own inverse.
  return glm::mat3(toRay) * (rayTarget - rayPoint);
}

std::vector<FrameMesh> frameMeshes(const FrameRequest& request) {
  std::vector<FrameMesh> out;
  if (request.meshes.empty())
    return out;
  const glm::mat4 toRay = worldToRay(request);
  for (const RenderMesh& rm : request.meshes) {
    if (!rm.mesh || rm.mesh->triangles.empty() || rm.opacity <= 0.0f)
      continue;
    FrameMesh m;
    m.mesh = rm.mesh;
    m.bounds = rm.bounds ? *rm.bounds : meshBounds(*rm.mesh);
    m.toRay = toRay * rm.toWorld;
    m.normalToRay = glm::transpose(glm::inverse(glm::mat3(m.toRay)));
    m.color = rm.color;
    m.opacity = std::min(rm.opacity, 1.0f);
    m.lighting = rm.lighting ? 1 : 0;
    out.push_back(m);
  }
  return out;
}

bool meshRayBounds(const FrameRequest& request, glm::vec3& lo, glm::vec3& hi) {
  bool any = false;
  for (const FrameMesh& m : frameMeshes(request)) {
    const MeshBounds& b = m.bounds;
    for (int corner = 0; corner < 8; ++corner) {
      const glm::vec3 p((corner & 1) ? b.max.x : b.min.x, (corner & 2) ? b.max.y : b.min.y,
                        (corner & 4) ? b.max.z : b.min.z);
      const glm::vec3 q = glm::vec3(m.toRay * glm::vec4(p, 1.0f));
      lo = any ? glm::min(lo, q) : q;
      hi = any ? glm::max(hi, q) : q;
      any = true;
    }
  }
  return any;
}

MeshBounds framedBox(const FrameRequest& request) {
  if (request.framing)
    return *request.framing;
  glm::vec3 lo, hi, meshLo, meshHi;
  dataRayBox(request, lo, hi);
  if (meshRayBounds(request, meshLo, meshHi)) {
    lo = glm::min(lo, meshLo);
    hi = glm::max(hi, meshHi);
  }
  // The ray world's axes are the world's, y and z reversed: its inverse is
  // itself up to the translation.
  const glm::mat4 toWorld = glm::inverse(worldToRay(request));
  const glm::vec3 a = glm::vec3(toWorld * glm::vec4(lo, 1.0f));
  const glm::vec3 b = glm::vec3(toWorld * glm::vec4(hi, 1.0f));
  return {glm::min(a, b), glm::max(a, b)};
}

PixelRay pixelRay(const RayGeometry& geo, const FrameRequest& request, std::size_t px,
                  std::size_t py) {
  const glm::vec2 ndc(
      (static_cast<float>(px) + 0.5f) / static_cast<float>(request.width) * 2.0f - 1.0f,
      1.0f - (static_cast<float>(py) + 0.5f) / static_cast<float>(request.height) * 2.0f);
  const glm::vec4 p0 = geo.inverseViewProjection * glm::vec4(ndc, -1.0f, 1.0f);
  const glm::vec4 p1 = geo.inverseViewProjection * glm::vec4(ndc, 1.0f, 1.0f);
  PixelRay ray;
  ray.origin = glm::vec3(p0) / p0.w;
  ray.dir = glm::normalize(glm::vec3(p1) / p1.w - ray.origin);
  return ray;
}

glm::vec4 surfaceColor(const FrameMesh& mesh, glm::vec3 normal, const PixelRay& ray, float t,
                       const RayGeometry& geo, const ViewSettings& view) {
  glm::vec3 c = shader::meshShade(mesh.color, normal, ray.dir, mesh.lighting);
  if (view.depthCue) {
    const glm::vec3 p = ray.origin + t * ray.dir;
    const float depth =
        -(geo.view[0][2] * p.x + geo.view[1][2] * p.y + geo.view[2][2] * p.z + geo.view[3][2]);
    c = shader::depthCue(c, depth, geo.depthFront, geo.depthBack, view.depthCueScale,
                         view.background);
  }
  return glm::vec4(c * mesh.opacity, mesh.opacity);
}

RayTriangles rayTriangles(const std::vector<FrameMesh>& meshes, const RayGeometry& geo,
                          const FrameRequest& request, unsigned threads) {
  RayTriangles out;
  std::size_t vertices = 0, triangles = 0;
  for (const FrameMesh& m : meshes) {
    vertices += m.mesh->positions.size();
    triangles += m.mesh->triangles.size();
  }
  out.positions.resize(vertices);
  out.normals.resize(vertices);
  out.screen.resize(vertices);
  out.triangles.reserve(triangles);
  out.meshOf.reserve(triangles);
  const float W = static_cast<float>(request.width), H = static_cast<float>(request.height);
  std::size_t base = 0;
  for (std::size_t mi = 0; mi < meshes.size(); ++mi) {
    const FrameMesh& m = meshes[mi];
    const TriangleMesh& mesh = *m.mesh;
    const bool hasNormals = mesh.normals.size() == mesh.positions.size();
    parallelFor(0, (mesh.positions.size() + 4095) / 4096, threads, [&](std::size_t block) {
      const std::size_t end = std::min(mesh.positions.size(), (block + 1) * 4096);
      for (std::size_t i = block * 4096; i < end; ++i) {
        const glm::vec3 p = glm::vec3(m.toRay * glm::vec4(mesh.positions[i], 1.0f));
        out.positions[base + i] = p;
        out.normals[base + i] = hasNormals ? m.normalToRay * mesh.normals[i] : glm::vec3(0.0f);
        const glm::vec4 clip = geo.viewProjection * glm::vec4(p, 1.0f);
        const float w = clip.w;
        out.screen[base + i] = glm::vec3((clip.x / w + 1.0f) * 0.5f * W - 0.5f,
                                         (1.0f - clip.y / w) * 0.5f * H - 0.5f, w);
      }
    });
    const auto offset = static_cast<std::uint32_t>(base);
    for (const auto& t : mesh.triangles) {
      out.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
      out.meshOf.push_back(static_cast<std::uint32_t>(mi));
    }
    base += mesh.positions.size();
  }
  return out;
}

ScreenBins binTriangles(const RayTriangles& tris, const FrameRequest::Region& region,
                        std::size_t tileSize, unsigned threads) {
  ScreenBins b;
  b.size = tileSize;
  b.columns = (region.width + tileSize - 1) / tileSize;
  b.rows = (region.height + tileSize - 1) / tileSize;
  const std::size_t n = tris.triangles.size(), tiles = b.count();
  const float x0 = static_cast<float>(region.x), y0 = static_cast<float>(region.y);
  const float size = static_cast<float>(tileSize);
  // Each triangle's range of tiles (empty when it cannot cover a pixel).
  struct Range {
    std::uint16_t i0, i1, j0, j1;
  };
  std::vector<Range> ranges(n);
  constexpr std::size_t kChunk = 65536;
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
  std::vector<std::vector<std::uint32_t>> counts(chunks);
  parallelFor(0, chunks, threads, [&](std::size_t chunk) {
    std::vector<std::uint32_t>& count = counts[chunk];
    count.assign(tiles, 0);
    const auto clampTile = [](float v, std::size_t limit) {
      return static_cast<std::uint16_t>(std::clamp(v, 0.0f, static_cast<float>(limit - 1)));
    };
    for (std::size_t i = chunk * kChunk; i < std::min(n, (chunk + 1) * kChunk); ++i) {
      const auto& t = tris.triangles[i];
      const glm::vec3 &a = tris.screen[t[0]], &c = tris.screen[t[1]], &d = tris.screen[t[2]];
      ranges[i] = Range{1, 0, 1, 0};
      // Behind the camera: never, as the camera frames every mesh.
      if (!(a.z > 0.0f && c.z > 0.0f && d.z > 0.0f))
        continue;
      // A pixel whose centre is inside lies within the box, widened
      // against rounding.
      const float lox = std::min({a.x, c.x, d.x}) - x0 - 0.5f;
      const float hix = std::max({a.x, c.x, d.x}) - x0 + 0.5f;
      const float loy = std::min({a.y, c.y, d.y}) - y0 - 0.5f;
      const float hiy = std::max({a.y, c.y, d.y}) - y0 + 0.5f;
      if (hix < 0.0f || hiy < 0.0f || !(lox < static_cast<float>(region.width)) ||
          !(loy < static_cast<float>(region.height)))
        continue;
      const Range r{clampTile(std::floor(lox / size), b.columns),
                    clampTile(std::floor(hix / size), b.columns),
                    clampTile(std::floor(loy / size), b.rows),
                    clampTile(std::floor(hiy / size), b.rows)};
      ranges[i] = r;
      for (std::size_t j = r.j0; j <= r.j1; ++j)
        for (std::size_t k = r.i0; k <= r.i1; ++k)
          ++count[j * b.columns + k];
    }
  });
  // Offsets of each tile, and of each chunk within each tile.
  b.offsets.assign(tiles + 1, 0);
  std::size_t total = 0;
  for (std::size_t tile = 0; tile < tiles; ++tile) {
    b.offsets[tile] = static_cast<std::uint32_t>(total);
    for (std::vector<std::uint32_t>& count : counts) {
      const std::uint32_t c = count[tile];
      count[tile] = static_cast<std::uint32_t>(total);
      total += c;
    }
  }
  b.offsets[tiles] = static_cast<std::uint32_t>(total);
  b.items.resize(total);
  parallelFor(0, chunks, threads, [&](std::size_t chunk) {
    std::vector<std::uint32_t>& next = counts[chunk];
    for (std::size_t i = chunk * kChunk; i < std::min(n, (chunk + 1) * kChunk); ++i) {
      const Range& r = ranges[i];
      for (std::size_t j = r.j0; j <= r.j1; ++j)
        for (std::size_t k = r.i0; k <= r.i1; ++k)
          b.items[next[j * b.columns + k]++] = static_cast<std::uint32_t>(i);
    }
  });
  return b;
}

std::size_t peelLayerCount(const FrameRequest& request, const std::vector<FrameMesh>& meshes) {
  if (meshes.empty())
    return 0;
  return static_cast<std::size_t>(std::clamp(request.view.peelLayers, 1, 8));
}

}  // namespace fluxel

// Draws the objects of the synthetic specimen one slice at a time. Each
// object is visited only inside its bounding box (and for ellipsoids only
// inside the exact span of each row), so the cost follows the voxels the
// objects cover, not voxels × objects. Objects combine by maximum, which does
// not depend on drawing order; together with per-voxel hashing for texture
// this makes a slice's values independent of which thread draws it.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/geometric.hpp>

#include "process/Random.h"
#include "process/SampleScene.h"

namespace fluxel::sample {
namespace {

// Profile across an object: flat inside, a soft rim over the outer part so
// objects are not aliased before the blur.
float edge(float d2, float sharpness) {
  return std::min(1.0f, (1.0f - d2) * sharpness);
}

// A periodic band profile in [0.3, 1], bright at integer phase. A polynomial
// rather than cos(): cheaper per voxel and the same on every libm.
float striation(float phase) {
  const float u = phase - std::floor(phase) - 0.5f;  // -0.5 .. 0.5, bands at ±0.5
  const float b = 4.0f * u * u;
  return 0.3f + 0.7f * b * b;
}

void drawRegions(const Scene& scene, const ChannelScene& channel, std::size_t z, float* slice) {
  const auto nx = static_cast<int>(scene.size.x);
  const auto ny = static_cast<int>(scene.size.y);
  std::fill(slice, slice + static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny), 0.0f);
  for (const Region& r : channel.regions) {
    const float dz = (static_cast<float>(z) - r.center.z) * r.inverseRadii.z;
    if (dz * dz >= 1.0f) {
      continue;
    }
    for (int y = 0; y < ny; ++y) {
      const float dy = (static_cast<float>(y) - r.center.y) * r.inverseRadii.y;
      const float rest = 1.0f - dy * dy - dz * dz;
      if (rest <= 0.0f) {
        continue;
      }
      // The row crosses the ellipsoid where ((x - cx) / rx)² < rest.
      const float half = std::sqrt(rest) / r.inverseRadii.x;
      const int xa = std::max(0, static_cast<int>(std::ceil(r.center.x - half)));
      const int xb = std::min(nx - 1, static_cast<int>(std::floor(r.center.x + half)));
      float* row = slice + static_cast<std::size_t>(y) * static_cast<std::size_t>(nx);
      for (int x = xa; x <= xb; ++x) {
        const float dx = (static_cast<float>(x) - r.center.x) * r.inverseRadii.x;
        const float g = rest - dx * dx;  // 0 on the surface, 1 at the centre
        if (g <= 0.0f) {
          continue;
        }
        float v = r.level * std::min(1.0f, g * 4.0f);
        if (r.rim > 0.0f) {
          v += r.rim * std::max(0.0f, 1.0f - std::abs(g - 0.06f) * 16.0f);
        }
        row[x] = std::max(row[x], v);
      }
    }
  }
}

// Multiplies the slice by 1 + amplitude * (noise - 0.5) * 2, interpolating
// the lattice first along z (once per slice), then y (per row), then x.
void modulate(const Scene& scene, const ValueNoise& noise, std::size_t z, float* slice) {
  if (noise.amplitude <= 0.0f || noise.values.empty()) {
    return;
  }
  const std::size_t nx = scene.size.x, ny = scene.size.y;
  auto split = [](float p, std::size_t n, std::size_t& i) {
    const float f = std::max(0.0f, p);
    i = std::min(static_cast<std::size_t>(f), n - 2);
    return std::min(1.0f, f - static_cast<float>(i));
  };
  std::size_t iz = 0;
  const float tz = split(static_cast<float>(z) / noise.cell.z, noise.nz, iz);
  std::vector<float> plane(noise.nx * noise.ny), line(noise.nx);
  for (std::size_t i = 0; i < plane.size(); ++i) {
    const float a = noise.values[iz * plane.size() + i];
    const float b = noise.values[(iz + 1) * plane.size() + i];
    plane[i] = a + (b - a) * tz;
  }
  for (std::size_t y = 0; y < ny; ++y) {
    std::size_t iy = 0;
    const float ty = split(static_cast<float>(y) / noise.cell.y, noise.ny, iy);
    for (std::size_t i = 0; i < noise.nx; ++i) {
      const float a = plane[iy * noise.nx + i];
      const float b = plane[(iy + 1) * noise.nx + i];
      line[i] = a + (b - a) * ty;
    }
    float* row = slice + y * nx;
    for (std::size_t x = 0; x < nx; ++x) {
      if (row[x] == 0.0f) {
        continue;
      }
      std::size_t ix = 0;
      const float tx = split(static_cast<float>(x) / noise.cell.x, noise.nx, ix);
      const float n = line[ix] + (line[ix + 1] - line[ix]) * tx;
      row[x] *= 1.0f + noise.amplitude * (2.0f * n - 1.0f);
    }
  }
}

void drawBlob(const Blob& b, int nx, int z, float* slice) {
  const glm::mat3& m = b.form;  // column-major; symmetric, so m[i][j] == m[j][i]
  const float dz = static_cast<float>(z) - b.center.z;
  const float a = m[0][0];
  for (int y = b.box.y0; y <= b.box.y1; ++y) {
    const float dy = static_cast<float>(y) - b.center.y;
    // d²(dx) = a dx² + 2 h dx + c along the row; solve d² < 1 for the span.
    const float h = m[0][1] * dy + m[0][2] * dz;
    const float c = m[1][1] * dy * dy + 2.0f * m[1][2] * dy * dz + m[2][2] * dz * dz;
    const float disc = h * h - a * (c - 1.0f);
    if (disc <= 0.0f) {
      continue;
    }
    const float root = std::sqrt(disc);
    const int xa = std::max(b.box.x0, static_cast<int>(std::ceil(b.center.x + (-h - root) / a)));
    const int xb = std::min(b.box.x1, static_cast<int>(std::floor(b.center.x + (-h + root) / a)));
    float* row = slice + static_cast<std::ptrdiff_t>(y) * nx;
    for (int x = xa; x <= xb; ++x) {
      const float dx = static_cast<float>(x) - b.center.x;
      const float d2 = (a * dx + 2.0f * h) * dx + c;
      if (d2 >= 1.0f) {
        continue;
      }
      float v = b.intensity * edge(d2, 3.0f);
      if (b.texture > 0.0f) {
        v *= 1.0f - b.texture * hashToUnit(static_cast<std::uint32_t>(x),
                                           static_cast<std::uint32_t>(y),
                                           static_cast<std::uint32_t>(z), b.id);
      }
      row[x] = std::max(row[x], v);
    }
  }
}

void drawTube(const Tube& t, int nx, int z, float* slice) {
  const glm::vec3 d = t.b - t.a;
  const float len2 = glm::dot(d, d);
  const float inv = len2 > 0.0f ? 1.0f / len2 : 0.0f;
  const float wz = static_cast<float>(z) * t.scale.z - t.a.z;
  for (int y = t.box.y0; y <= t.box.y1; ++y) {
    const float wy = static_cast<float>(y) * t.scale.y - t.a.y;
    const float along = wy * d.y + wz * d.z;
    float* row = slice + static_cast<std::ptrdiff_t>(y) * nx;
    for (int x = t.box.x0; x <= t.box.x1; ++x) {
      const float wx = static_cast<float>(x) * t.scale.x - t.a.x;
      const float projection = (wx * d.x + along) * inv;
      const float s = std::clamp(projection, 0.0f, 1.0f);
      const float ex = wx - s * d.x, ey = wy - s * d.y, ez = wz - s * d.z;
      const float d2 = ex * ex + ey * ey + ez * ez;
      if (d2 >= 1.0f) {
        continue;
      }
      float v = t.intensity * edge(d2, 2.0f);
      // Unclamped, so that the bands run on through the rounded ends where
      // segments of a fibre overlap instead of freezing into a bright cap.
      if (t.cycles != 0.0f) {
        v *= striation(t.phase + projection * t.cycles);
      }
      row[x] = std::max(row[x], v);
    }
  }
}

}  // namespace

SliceBins binBySlice(const ChannelScene& channel, std::size_t depth) {
  SliceBins bins;
  bins.blobs.resize(depth);
  bins.tubes.resize(depth);
  for (std::size_t i = 0; i < channel.blobs.size(); ++i) {
    const Box& box = channel.blobs[i].box;
    if (box.empty()) {
      continue;
    }
    for (int z = box.z0; z <= box.z1; ++z) {
      bins.blobs[z].push_back(static_cast<std::uint32_t>(i));
    }
  }
  for (std::size_t i = 0; i < channel.tubes.size(); ++i) {
    const Box& box = channel.tubes[i].box;
    if (box.empty()) {
      continue;
    }
    for (int z = box.z0; z <= box.z1; ++z) {
      bins.tubes[z].push_back(static_cast<std::uint32_t>(i));
    }
  }
  return bins;
}

void drawSlice(const Scene& scene, const ChannelScene& channel, const SliceBins& bins,
               std::size_t z, float* slice) {
  drawRegions(scene, channel, z, slice);
  modulate(scene, channel.noise, z, slice);
  const auto nx = static_cast<int>(scene.size.x);
  const auto zi = static_cast<int>(z);
  for (std::uint32_t i : bins.blobs[z]) {
    drawBlob(channel.blobs[i], nx, zi, slice);
  }
  for (std::uint32_t i : bins.tubes[z]) {
    drawTube(channel.tubes[i], nx, zi, slice);
  }
}

}  // namespace fluxel::sample

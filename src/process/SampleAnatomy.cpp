// The head layout, the shape-to-voxel helpers, the nuclei and the diffuse
// stain, and buildScene, which puts the channels together.

#include "process/SampleAnatomy.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/matrix.hpp>

#include "process/SampleGenerator.h"

namespace fluxel::sample {

using glm::dvec3;

Frame makeFrame(const Extent& size, const glm::dvec3& spacing) {
  Frame f;
  f.voxels =
      dvec3(static_cast<double>(size.x), static_cast<double>(size.y), static_cast<double>(size.z));
  f.spacing = spacing;
  f.extent = f.voxels * spacing;
  f.scale = std::min(f.extent.x, f.extent.y) / 256.0;
  f.lateral = std::min(spacing.x, spacing.y);
  return f;
}

Anatomy makeAnatomy(const Frame& f) {
  auto shape = [&f](double u, double v, double w, double ru, double rv, double rw) {
    return Ellipsoid{f.at(u, v, w), f.at(ru, rv, rw)};
  };
  Anatomy a;
  a.envelope = shape(0.52, 0.5, 0.5, 0.46, 0.44, 0.42);
  a.forebrain = shape(0.25, 0.5, 0.42, 0.13, 0.15, 0.26);
  a.hindbrain = shape(0.76, 0.5, 0.48, 0.22, 0.17, 0.30);
  for (int side = 0; side < 2; ++side) {
    const double s = side == 0 ? -1.0 : 1.0;  // towards the side's edge
    a.tectum[side] = shape(0.48, 0.5 + s * 0.13, 0.40, 0.16, 0.13, 0.28);
    // The tectal neuropil: the dorsolateral layer where retinal axons end
    // and which cell bodies avoid, so fibres and nuclei meet at a boundary.
    a.neuropil[side] = shape(0.51, 0.5 + s * 0.18, 0.34, 0.11, 0.075, 0.19);
    a.eye[side] = shape(0.25, 0.5 + s * 0.31, 0.55, 0.15, 0.14, 0.34);
    a.lens[side] = shape(0.22, 0.5 + s * 0.37, 0.55, 0.06, 0.06, 0.15);
  }
  a.chiasm = f.at(0.33, 0.5, 0.62);
  return a;
}

bool Anatomy::inBrain(const dvec3& p) const {
  return forebrain.contains(p) || hindbrain.contains(p) || tectum[0].contains(p) ||
         tectum[1].contains(p);
}

namespace {

Box clipBox(const Frame& f, const dvec3& lo, const dvec3& hi) {
  auto low = [](double v, double n) { return static_cast<int>(std::ceil(std::clamp(v, -1.0, n))); };
  auto high = [](double v, double n) {
    return static_cast<int>(std::floor(std::clamp(v, -1.0, n)));
  };
  Box b;
  b.x0 = std::max(0, low(lo.x, f.voxels.x));
  b.y0 = std::max(0, low(lo.y, f.voxels.y));
  b.z0 = std::max(0, low(lo.z, f.voxels.z));
  b.x1 = std::min(static_cast<int>(f.voxels.x) - 1, high(hi.x, f.voxels.x));
  b.y1 = std::min(static_cast<int>(f.voxels.y) - 1, high(hi.y, f.voxels.y));
  b.z1 = std::min(static_cast<int>(f.voxels.z) - 1, high(hi.z, f.voxels.z));
  return b;
}

}  // namespace

Blob makeBlob(const Frame& f, const dvec3& center, const dvec3& radii, const glm::dmat3& rotation,
              float intensity, float texture, std::uint32_t id, double minVoxels) {
  // Covariance-like shape matrix R diag(r²) Rᵀ, then into voxel units.
  const glm::dmat3 d(radii.x * radii.x, 0, 0, 0, radii.y * radii.y, 0, 0, 0, radii.z * radii.z);
  glm::dmat3 shape = rotation * d * glm::transpose(rotation);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      shape[i][j] /= f.spacing[i] * f.spacing[j];
    }
  }
  // Raising the diagonal keeps the matrix positive definite.
  for (int i = 0; i < 3; ++i) {
    shape[i][i] = std::max(shape[i][i], minVoxels * minVoxels);
  }

  Blob b;
  const dvec3 c = f.toVoxel(center);
  const dvec3 half(std::sqrt(shape[0][0]), std::sqrt(shape[1][1]), std::sqrt(shape[2][2]));
  b.center = glm::vec3(c);
  b.form = glm::mat3(glm::inverse(shape));
  b.intensity = intensity;
  b.texture = texture;
  b.id = id;
  b.box = clipBox(f, c - half, c + half);
  return b;
}

Tube makeTube(const Frame& f, const dvec3& a, const dvec3& b, double radius, float intensity,
              double phase, double cycles) {
  // At least 0.6 voxel along every axis: a thin fibre then always covers a
  // voxel centre where it crosses a row, column or slice.
  const dvec3 r = glm::max(dvec3(radius) / f.spacing, dvec3(0.6));
  const dvec3 va = f.toVoxel(a), vb = f.toVoxel(b);
  Tube t;
  t.scale = glm::vec3(1.0 / r);
  t.a = glm::vec3(va / r);
  t.b = glm::vec3(vb / r);
  t.intensity = intensity;
  t.phase = static_cast<float>(phase - std::floor(phase));
  t.cycles = static_cast<float>(cycles);
  t.box = clipBox(f, glm::min(va, vb) - r, glm::max(va, vb) + r);
  return t;
}

void addRegion(const Frame& f, ChannelScene& channel, const Ellipsoid& shape, float level,
               float rim) {
  Region r;
  r.center = glm::vec3(f.toVoxel(shape.center));
  r.inverseRadii = glm::vec3(f.spacing / shape.radii);
  r.level = level;
  r.rim = rim;
  channel.regions.push_back(r);
}

dvec3 randomVector(Rng& rng, double lo, double hi) {
  const double x = rng.uniform(lo, hi);
  const double y = rng.uniform(lo, hi);
  return {x, y, rng.uniform(lo, hi)};
}

dvec3 randomNormals(Rng& rng) {
  const double x = rng.normal();
  const double y = rng.normal();
  return {x, y, rng.normal()};
}

dvec3 randomUnit(Rng& rng) {
  for (;;) {
    const dvec3 v = randomVector(rng, -1.0, 1.0);
    const double l2 = glm::dot(v, v);
    if (l2 > 1e-4 && l2 <= 1.0) {
      return v / std::sqrt(l2);
    }
  }
}

glm::dmat3 randomRotation(Rng& rng) {
  for (;;) {
    // One draw per statement: the order of evaluation of function
    // arguments is unspecified, and the data must not depend on it.
    const double w = rng.uniform(-1, 1);
    const glm::dquat q(w, randomVector(rng, -1.0, 1.0));
    const double l2 = glm::dot(q, q);
    if (l2 > 1e-4 && l2 <= 1.0) {
      return glm::mat3_cast(q / std::sqrt(l2));
    }
  }
}

namespace {

// Blue-noise points: each cell of a lattice over [lo, hi) tries a few random
// spots and keeps the first that `wanted` accepts (it returns the chance of
// a nucleus there) and that keeps `spacing` (in cells) from the points kept
// in neighbouring cells. Dense, irregular, without a grid look, and with the
// modest overlaps that packed nuclei show.
template <typename Wanted, typename Emit>
void scatter(Rng& rng, const dvec3& lo, const dvec3& hi, const dvec3& pitch, double spacing,
             Wanted&& wanted, Emit&& emit) {
  const glm::ivec3 n = glm::max(glm::ivec3(glm::ceil((hi - lo) / pitch)), glm::ivec3(0));
  std::vector<dvec3> kept(static_cast<std::size_t>(n.x) * n.y * n.z);
  std::vector<bool> filled(kept.size(), false);
  auto cell = [&](int x, int y, int z) {
    return (static_cast<std::size_t>(z) * n.y + y) * n.x + x;
  };
  auto clear = [&](const dvec3& u, int x, int y, int z) {
    for (int dz = std::max(0, z - 1); dz <= std::min(n.z - 1, z + 1); ++dz) {
      for (int dy = std::max(0, y - 1); dy <= std::min(n.y - 1, y + 1); ++dy) {
        for (int dx = std::max(0, x - 1); dx <= std::min(n.x - 1, x + 1); ++dx) {
          const std::size_t i = cell(dx, dy, dz);
          if (filled[i] && glm::length(kept[i] - u) < spacing) {
            return false;
          }
        }
      }
    }
    return true;
  };
  for (int z = 0; z < n.z; ++z) {
    for (int y = 0; y < n.y; ++y) {
      for (int x = 0; x < n.x; ++x) {
        for (int attempt = 0; attempt < 4; ++attempt) {
          const dvec3 u = dvec3(x, y, z) + randomVector(rng, 0.0, 1.0);
          const dvec3 p = lo + u * pitch;
          const double chance = wanted(p);
          if (chance <= 0.0) {
            continue;  // outside: another spot may be inside
          }
          if (!rng.chance(chance)) {
            break;
          }
          if (!clear(u, x, y, z)) {
            continue;
          }
          kept[cell(x, y, z)] = u;
          filled[cell(x, y, z)] = true;
          emit(p);
          break;
        }
      }
    }
  }
}

}  // namespace

void addNuclei(const Frame& f, const Anatomy& anatomy, Rng& rng, ChannelScene& channel) {
  // Nuclei of about 6 µm, never under 3 voxels across laterally.
  const double radius = std::max(3.0 * f.scale, 1.5 * f.lateral);
  std::uint32_t id = 0;
  auto emit = [&](const dvec3& p, double size, float brightness) {
    // Slightly irregular ellipsoids in random orientations; a few small,
    // bright ones like condensed mitotic chromatin.
    const bool mitotic = rng.chance(0.03);
    const double r = radius * size * (mitotic ? 0.7 : 1.0);
    const dvec3 radii =
        r * dvec3(1.0, 1.0, 0.95) * (1.0 + glm::dvec3(0.12, 0.12, 0.1) * randomNormals(rng));
    const double level = mitotic ? 1.45 : brightness * (0.55 + 0.45 * rng.uniform());
    channel.blobs.push_back(makeBlob(f, p, glm::max(radii, dvec3(0.5 * r)), randomRotation(rng),
                                     static_cast<float>(175.0 * level), mitotic ? 0.15f : 0.4f,
                                     id++));
  };
  // Per axis, since along a coarse z the anti-aliasing minimum makes
  // nuclei taller than they are wide.
  auto pitchFor = [&](double r) { return 1.9 * glm::max(dvec3(r), 0.75 * f.spacing); };

  // The brain packed tightly, the tectal neuropil nearly empty, loose
  // mesenchyme elsewhere in the head.
  const Ellipsoid& env = anatomy.envelope;
  const auto& eye = anatomy.eye;
  auto brain = [&](const dvec3& p) {
    if (eye[0].contains(p) || eye[1].contains(p)) {
      return 0.0;
    }
    if (anatomy.neuropil[0].contains(p) || anatomy.neuropil[1].contains(p)) {
      return 0.03;
    }
    if (anatomy.inBrain(p)) {
      return 0.95;
    }
    return env.contains(p) ? 0.25 : 0.0;
  };
  scatter(rng, glm::max(env.center - env.radii, dvec3(0.0)),
          glm::min(env.center + env.radii, f.extent), pitchFor(radius), 0.75, brain,
          [&](const dvec3& p) { emit(p, anatomy.inBrain(p) ? 1.0 : 1.1, 1.0f); });

  // The retina in its layers (ganglion cells, inner and outer nuclear
  // layers) with smaller nuclei, so each eye shows concentric rings.
  for (const Ellipsoid& e : eye) {
    auto retina = [&](const dvec3& p) {
      const double rho = std::sqrt(e.distance2(p));
      const bool layer =
          (rho > 0.5 && rho < 0.6) || (rho > 0.66 && rho < 0.84) || (rho > 0.88 && rho < 0.98);
      return layer ? 0.97 : 0.0;
    };
    scatter(rng, glm::max(e.center - e.radii, dvec3(0.0)), glm::min(e.center + e.radii, f.extent),
            pitchFor(0.75 * radius), 0.8, retina, [&](const dvec3& p) { emit(p, 0.75, 0.9f); });
  }
  addRegion(f, channel, anatomy.envelope, 5.0f);
}

void addTissueStain(const Frame& f, const Anatomy& anatomy, Rng& rng, ChannelScene& channel) {
  // A general stain: brighter brain and retina, a bright lens (lenses are
  // strongly autofluorescent) and skin rim, all mottled by a coarse noise
  // lattice of ~12 µm cells.
  addRegion(f, channel, anatomy.envelope, 28.0f, 30.0f);
  addRegion(f, channel, anatomy.forebrain, 55.0f);
  addRegion(f, channel, anatomy.hindbrain, 50.0f);
  for (int side = 0; side < 2; ++side) {
    addRegion(f, channel, anatomy.tectum[side], 60.0f);
    addRegion(f, channel, anatomy.neuropil[side], 75.0f);
    addRegion(f, channel, anatomy.eye[side], 45.0f, 35.0f);
    addRegion(f, channel, anatomy.lens[side], 95.0f);
  }
  ValueNoise& n = channel.noise;
  n.amplitude = 0.45f;
  const dvec3 cell = glm::max(dvec3(12.0 * f.scale) / f.spacing, dvec3(3.0));
  n.cell = glm::vec3(cell);
  const dvec3 count = glm::ceil(f.voxels / cell) + 2.0;
  n.nx = static_cast<std::size_t>(count.x);
  n.ny = static_cast<std::size_t>(count.y);
  n.nz = static_cast<std::size_t>(count.z);
  n.values.resize(n.nx * n.ny * n.nz);
  for (float& v : n.values) {
    v = static_cast<float>(rng.uniform());
  }
}

Scene buildScene(const SampleOptions& options) {
  const Frame frame = makeFrame(options.size, options.spacing);
  const Anatomy anatomy = makeAnatomy(frame);
  Scene scene;
  scene.size = options.size;
  // Confocal point-spread function: about 0.3 µm laterally and 1.6 µm
  // axially (standard deviation), so z is the blurrier direction; at least
  // half a voxel to anti-alias, at most 2.5 voxels to bound the cost.
  const dvec3 psf(0.3, 0.3, 1.6);
  scene.blurSigma = glm::vec3(glm::clamp(psf / options.spacing, dvec3(0.5), dvec3(2.5)));
  scene.depthAttenuation = 0.5f;
  scene.channels.resize(options.channels);
  for (std::size_t c = 0; c < options.channels; ++c) {
    Rng rng(hashCombine(options.seed, 0x5CE4E, c));
    ChannelScene& channel = scene.channels[c];
    switch (c) {
      case 0:
        addFibres(frame, anatomy, rng, channel);
        break;
      case 1:
        addNuclei(frame, anatomy, rng, channel);
        break;
      case 2:
        addMuscle(frame, anatomy, rng, channel);
        break;
      default:
        addTissueStain(frame, anatomy, rng, channel);
        channel.offset = 8.0f;
        break;
    }
  }
  return scene;
}

}  // namespace fluxel::sample

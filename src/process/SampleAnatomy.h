#pragma once

// Internal to the sample generator: the layout of the synthetic larval
// zebrafish head and the helpers that turn shapes in µm into the voxel
// primitives of SampleScene.h.
//
// Orientation, as in a dorsal-view stack: x runs anterior to posterior, y
// left to right, z from dorsal (first slice, nearest the objective) to
// ventral. Positions are fractions of the stack's physical extent, so the
// head fills any stack; sizes are in µm times `Frame::scale`, so features
// shrink and grow with the stack and a 64³ stack still shows every kind.

#include <array>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include "process/Random.h"
#include "process/SampleScene.h"

namespace fluxel::sample {

struct Frame {
  glm::dvec3 voxels{1.0};   // stack size in voxels
  glm::dvec3 spacing{1.0};  // µm per voxel
  glm::dvec3 extent{1.0};   // µm
  double scale = 1.0;       // 1 for a stack 256 µm wide
  double lateral = 1.0;     // the finer lateral spacing, µm

  // A point given as fractions of the extent, in µm.
  glm::dvec3 at(double u, double v, double w) const { return glm::dvec3(u, v, w) * extent; }
  glm::dvec3 toVoxel(const glm::dvec3& um) const { return um / spacing - 0.5; }
  bool inside(const glm::dvec3& um) const {
    return um.x >= 0 && um.y >= 0 && um.z >= 0 && um.x <= extent.x && um.y <= extent.y &&
           um.z <= extent.z;
  }
};

Frame makeFrame(const Extent& size, const glm::dvec3& spacing);

// An axis-aligned ellipsoid in µm.
struct Ellipsoid {
  glm::dvec3 center{0.0}, radii{1.0};
  // (d / r)² summed: below 1 inside.
  double distance2(const glm::dvec3& p) const {
    const glm::dvec3 d = (p - center) / radii;
    return d.x * d.x + d.y * d.y + d.z * d.z;
  }
  bool contains(const glm::dvec3& p) const { return distance2(p) < 1.0; }
};

// Index 0 is the left side (small y), 1 the right.
struct Anatomy {
  Ellipsoid envelope;  // the whole head: skin, mesenchyme
  Ellipsoid forebrain, hindbrain;
  std::array<Ellipsoid, 2> tectum, neuropil, eye, lens;
  // Where the optic nerves cross, ventral to the forebrain.
  glm::dvec3 chiasm{0.0};

  bool inBrain(const glm::dvec3& p) const;
};

Anatomy makeAnatomy(const Frame& frame);

// A solid ellipsoid with semi-axes `radii` (µm) along the columns of
// `rotation`, at least `minVoxels` across half of each voxel axis so that
// thin shapes never fall between voxel centres.
Blob makeBlob(const Frame& frame, const glm::dvec3& center, const glm::dvec3& radii,
              const glm::dmat3& rotation, float intensity, float texture, std::uint32_t id,
              double minVoxels = 0.75);
// A capsule from a to b (µm) of the given radius (µm).
Tube makeTube(const Frame& frame, const glm::dvec3& a, const glm::dvec3& b, double radius,
              float intensity, double phase = 0.0, double cycles = 0.0);
// Adds an axis-aligned ellipsoid region (a diffuse level) to a channel.
void addRegion(const Frame& frame, ChannelScene& channel, const Ellipsoid& shape, float level,
               float rim = 0.0f);

// Three uniform values in [lo, hi) and three standard normals, drawn in
// x, y, z order (never several draws in one expression: C++ leaves the
// order of evaluation of arguments and operands open).
glm::dvec3 randomVector(Rng& rng, double lo, double hi);
glm::dvec3 randomNormals(Rng& rng);
// A random direction, uniform on the sphere (rejection sampling, no trig).
glm::dvec3 randomUnit(Rng& rng);
// A random rotation, uniform (from a normalised random quaternion).
glm::dmat3 randomRotation(Rng& rng);

// The populations, each into its own channel.
void addFibres(const Frame& frame, const Anatomy& anatomy, Rng& rng, ChannelScene& channel);
void addNuclei(const Frame& frame, const Anatomy& anatomy, Rng& rng, ChannelScene& channel);
void addMuscle(const Frame& frame, const Anatomy& anatomy, Rng& rng, ChannelScene& channel);
void addTissueStain(const Frame& frame, const Anatomy& anatomy, Rng& rng, ChannelScene& channel);

}  // namespace fluxel::sample

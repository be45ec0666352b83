#pragma once

// Internal to the sample generator: the objects of the synthetic specimen
// (SampleScene.cpp places them, SampleRaster.cpp draws them). Everything is
// in voxel coordinates, voxel centres at integers, so drawing needs no
// knowledge of spacing.

#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include "core/Volume.h"

namespace fluxel {
struct SampleOptions;
}

namespace fluxel::sample {

// Inclusive voxel bounds, clipped to the volume; empty when lo > hi.
struct Box {
  int x0 = 0, x1 = -1, y0 = 0, y1 = -1, z0 = 0, z1 = -1;
  bool empty() const { return x0 > x1 || y0 > y1 || z0 > z1; }
};

// A solid ellipsoid: a nucleus, a soma, a varicosity.
struct Blob {
  glm::vec3 center{0.0f};
  glm::mat3 form{1.0f};  // d² = (p - center)ᵀ form (p - center), 1 on the surface
  float intensity = 0.0f;
  float texture = 0.0f;  // 0 smooth .. 1 grainy, like chromatin
  std::uint32_t id = 0;  // seeds the texture
  Box box;
};

// A capsule: points within distance 1 of the segment [a, b] once voxel
// coordinates are multiplied by `scale` (1 / radius in voxels, per axis, so
// tubes stay round in µm on anisotropic grids). Fibres are chains of these.
struct Tube {
  glm::vec3 a{0.0f}, b{0.0f};  // in scaled coordinates
  glm::vec3 scale{1.0f};
  float intensity = 0.0f;
  // Striation along the axis: phase (in periods) at a and the periods the
  // segment spans; cycles == 0 means uniform.
  float phase = 0.0f, cycles = 0.0f;
  Box box;
};

// A smooth axis-aligned ellipsoidal region of diffuse signal (tissue
// autofluorescence, a general stain), brightest inside, optionally with a
// brighter rim like skin.
struct Region {
  glm::vec3 center{0.0f};
  glm::vec3 inverseRadii{1.0f};  // 1 / semi-axis in voxels
  float level = 0.0f;
  float rim = 0.0f;  // extra level just inside the surface
};

// A coarse lattice of random values, interpolated trilinearly, that
// modulates the regions of a channel by ±amplitude.
struct ValueNoise {
  float amplitude = 0.0f;
  glm::vec3 cell{1.0f};  // lattice spacing in voxels
  std::size_t nx = 0, ny = 0, nz = 0;
  std::vector<float> values;  // nx * ny * nz values in [0, 1], x fastest
};

struct ChannelScene {
  std::vector<Blob> blobs;
  std::vector<Tube> tubes;
  std::vector<Region> regions;
  ValueNoise noise;
  // Sensor model applied after the optics: dark level, read noise and
  // shot-noise gain, all in output counts.
  float offset = 6.0f;
  float readNoise = 1.5f;
  float gain = 0.6f;
};

struct Scene {
  Extent size;
  glm::vec3 blurSigma{1.0f};      // point-spread function, standard deviation in voxels
  float depthAttenuation = 0.0f;  // signal falls by exp(-a) from first to last slice
  std::vector<ChannelScene> channels;
};

// Places every object of every requested channel. Each channel draws from
// its own stream derived from the seed, so channel 0 is the same whether 1
// or 4 channels are asked for.
Scene buildScene(const SampleOptions& options);

// Objects per slice, so drawing a slice looks only at what crosses it.
struct SliceBins {
  std::vector<std::vector<std::uint32_t>> blobs, tubes;
};
SliceBins binBySlice(const ChannelScene& channel, std::size_t depth);

// Draws slice z of one channel (regions, then the brightest of the objects
// covering each voxel) into `slice` (size.x * size.y floats, overwritten).
void drawSlice(const Scene& scene, const ChannelScene& channel, const SliceBins& bins,
               std::size_t z, float* slice);

}  // namespace fluxel::sample

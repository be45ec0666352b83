#pragma once

#include <cstddef>
#include <cstdint>

#include <glm/vec3.hpp>

#include "core/Dataset.h"
#include "core/SlabSource.h"
#include "core/Volume.h"

namespace fluxel {

// What to generate. The defaults give the stack the tests, benchmarks and
// demo share: 512×512×160, three channels, as a confocal scan of a larval
// zebrafish head seen from above would look (the paper's example data).
struct SampleOptions {
  Extent size{512, 512, 160};
  // 1..4: 0 fibres (sparse branching axons), 1 nuclei (dense blobs),
  // 2 muscle (striated bands), 3 a diffuse tissue stain.
  std::size_t channels = 3;
  std::uint64_t seed = 1;
  // Voxel size in µm; z is coarser, as in confocal stacks.
  glm::dvec3 spacing{0.5, 0.5, 2.0};
  // 0 = all hardware threads. The result does not depend on it.
  unsigned threads = 0;
};

// A procedural, deterministic multi-channel uint8 stack: the same options
// (whatever `threads`) give the same bytes. Features scale with the size, so
// a small stack still holds fibres, nuclei and bands. Channels are named
// "Fibres", "Nuclei", "Muscle", "Tissue" with Fiji-like colours; spacing is
// in "µm". Throws Error(InvalidArgument) for an empty size, a channel count
// outside 1..4, a non-positive spacing or a stack too large to allocate.
Dataset generateSample(const SampleOptions& options);

// The same sample as a series drawn slab by slab as it is read, for one far
// larger than memory (fluxel sample --zarr): any slab holds the bytes of
// generateSample's planes. Its size is not limited by memory.
SlabSeries sampleSeries(const SampleOptions& options);

}  // namespace fluxel

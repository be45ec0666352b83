#pragma once

#include <array>
#include <cstddef>
#include <memory>
#include <vector>

#include "core/LargeBuffer.h"
#include "core/Volume.h"
#include "render/BlockRanges.h"

namespace fluxel {

// The CPU ray caster's copy of up to four channels of one extent: the
// channels interleaved voxel by voxel (one load reads every channel at a
// voxel, four lanes of a SIMD register), in the channels' common type
// (mixed types become floats normalized as textures read them), with a
// border of kBorder voxels repeating the edge on every side: what
// clamp-to-edge sampling reads, so the sampler reaches the whole
// neighbourhood of trilinear interpolation and central differences without
// a test. Unused components are zero. Rebuilt from the volumes, never the
// other way.
class MarchVolume {
 public:
  static constexpr std::size_t kBorder = 2;
  static constexpr std::size_t kLanes = 4;

  // Throws Error(TooLarge) when the copy cannot be allocated.
  explicit MarchVolume(std::vector<const Volume*> volumes);

  const std::vector<const Volume*>& volumes() const { return volumes_; }
  VoxelType type() const { return type_; }
  // Normalized value per stored unit: 1/255, 1/65535, or 1 for floats.
  float normalization() const { return textureNormalization(type_); }
  // Voxels along x, y, z, border included, and the element strides (values
  // of type T, four per voxel) between neighbours along y and z.
  const std::array<std::size_t, 3>& paddedExtent() const { return padded_; }
  std::size_t strideY() const { return padded_[0] * kLanes; }
  std::size_t strideZ() const { return padded_[0] * padded_[1] * kLanes; }
  template <typename T>
  const T* data() const {
    return reinterpret_cast<const T*>(storage_.get());
  }
  const BlockRanges& blockRanges(std::size_t c) const { return ranges_.at(c); }

  // Fine skipping: per pair of voxel cells along each axis, the largest
  // value of each component over the 3×3×3 voxels their samples
  // interpolate. Pair (i, j, k) holds the samples whose floor voxel, in
  // padded coordinates, is (2i or 2i + 1, 2j or 2j + 1, 2k or 2k + 1).
  // Four values per pair, in the stored type; a sample whose pair maximum
  // is below a channel's low threshold cannot show that channel.
  const std::array<std::size_t, 3>& pairGrid() const { return pairGrid_; }
  template <typename T>
  const T* pairMax() const {
    return reinterpret_cast<const T*>(pairMax_.get());
  }

 private:
  void computePairMax();

  std::vector<const Volume*> volumes_;
  VoxelType type_;
  std::array<std::size_t, 3> padded_{};
  LargeBuffer storage_{nullptr, nullptr};
  std::vector<BlockRanges> ranges_;
  std::array<std::size_t, 3> pairGrid_{};
  LargeBuffer pairMax_{nullptr, nullptr};
};

}  // namespace fluxel

#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include <epoxy/gl.h>

#include "core/Volume.h"
#include "render/BlockRanges.h"

namespace fluxel {

// The GPU side of up to four channels of one size, a cache of their voxels:
// 3D textures whose components are the channels (one texture fetch reads
// every channel at a point), in the channels' common type (mixed types are
// stored as floats normalized as the integer textures would read), split
// into bricks when the volume exceeds the largest texture the driver allows
// or the memory budget, and per-block value ranges for empty-space
// skipping. Rebuilt from the volumes, never the other way.
class VolumeBricks {
 public:
  static constexpr std::size_t kApron = 2;  // trilinear + central differences

  struct Brick {
    std::array<std::size_t, 3> begin{}, end{};              // owned voxels
    std::array<std::size_t, 3> regionBegin{}, regionEnd{};  // stored, with apron
    GLuint texture = 0;
  };

  // `maxEdge` is the longest brick edge in voxels (apron included);
  // `resident` keeps every brick's texture between frames, otherwise each is
  // uploaded when drawn and freed after.
  VolumeBricks(std::vector<const Volume*> volumes, std::size_t maxEdge, bool resident);
  ~VolumeBricks();
  VolumeBricks(const VolumeBricks&) = delete;
  VolumeBricks& operator=(const VolumeBricks&) = delete;

  const std::vector<const Volume*>& volumes() const { return volumes_; }
  std::size_t components() const { return volumes_.size(); }
  // Bytes of texture memory for the whole volume, aprons aside.
  static std::size_t textureBytes(const std::vector<const Volume*>& volumes);
  // What it keeps on the GPU between frames: all of it when resident, else
  // nothing (each brick is freed once drawn).
  std::size_t bytes() const { return resident_ ? textureBytes(volumes_) : 0; }
  bool resident() const { return resident_; }
  const std::vector<Brick>& bricks() const { return bricks_; }
  GLuint bind(std::size_t brick);  // uploads if needed; returns the texture
  void unbind(std::size_t brick);  // frees the texture unless resident

  // Per-block value ranges of component c, for empty-space skipping.
  const BlockRanges& blockRanges(std::size_t c) const { return ranges_.at(c); }

 private:
  void upload(Brick& brick);

  std::vector<const Volume*> volumes_;
  VoxelType type_;  // of the texture
  bool resident_;
  std::vector<Brick> bricks_;
  std::vector<BlockRanges> ranges_;
};

}  // namespace fluxel

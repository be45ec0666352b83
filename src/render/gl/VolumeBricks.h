#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include <epoxy/gl.h>

#include "core/Volume.h"

namespace fluxel {

// The GPU side of one volume, a cache of its voxels: 3D textures in the
// native type, split into bricks when the volume exceeds the largest texture
// the driver allows or the memory budget, and per-block value ranges for
// empty-space skipping. Rebuilt from the volume, never the other way.
class VolumeBricks {
 public:
  static constexpr std::size_t kBlock = 8;  // voxels per skipping block edge
  static constexpr std::size_t kApron = 2;  // trilinear + central differences

  struct Brick {
    std::array<std::size_t, 3> begin{}, end{};              // owned voxels
    std::array<std::size_t, 3> regionBegin{}, regionEnd{};  // stored, with apron
    GLuint texture = 0;
  };

  // `maxEdge` is the longest brick edge in voxels (apron included);
  // `resident` keeps every brick's texture between frames, otherwise each is
  // uploaded when drawn and freed after.
  VolumeBricks(const Volume& volume, std::size_t maxEdge, bool resident);
  ~VolumeBricks();
  VolumeBricks(const VolumeBricks&) = delete;
  VolumeBricks& operator=(const VolumeBricks&) = delete;

  const Volume& volume() const { return volume_; }
  const std::vector<Brick>& bricks() const { return bricks_; }
  GLuint bind(std::size_t brick);  // uploads if needed; returns the texture
  void unbind(std::size_t brick);  // frees the texture unless resident

  // Stored-value range (normalized as textures are: unsigned to [0, 1]) of
  // every voxel a sample inside each block can touch.
  const std::vector<float>& blockMin() const { return blockMin_; }
  const std::vector<float>& blockMax() const { return blockMax_; }
  std::array<std::size_t, 3> blockGrid() const { return grid_; }

 private:
  void computeBlockRanges();
  void upload(Brick& brick);

  const Volume& volume_;
  bool resident_;
  std::vector<Brick> bricks_;
  std::array<std::size_t, 3> grid_{};
  std::vector<float> blockMin_, blockMax_;
};

}  // namespace fluxel

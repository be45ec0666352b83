#include "core/BrickSource.h"

#include <algorithm>

namespace fluxel {

std::string describe(const BrickKey& key) {
  return "level " + std::to_string(key.level) + ", time point " + std::to_string(key.frame + 1) +
         ", channel " + std::to_string(key.channel + 1) + ", brick (" + std::to_string(key.x) +
         ", " + std::to_string(key.y) + ", " + std::to_string(key.z) + ")";
}

VoxelBox BrickSource::brickBox(const BrickKey& key) const {
  const BrickLevel& l = levels().at(key.level);
  VoxelBox b;
  b.x0 = key.x * l.brick.x;
  b.y0 = key.y * l.brick.y;
  b.z0 = key.z * l.brick.z;
  b.x1 = std::min(b.x0 + l.brick.x, l.extent.x);
  b.y1 = std::min(b.y0 + l.brick.y, l.extent.y);
  b.z1 = std::min(b.z0 + l.brick.z, l.extent.z);
  return b;
}

std::size_t BrickSource::brickBytes(const BrickKey& key) const {
  return brickBox(key).extent().voxelCount() * bytesPerVoxel(type());
}

}  // namespace fluxel

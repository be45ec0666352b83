#pragma once

#include <glm/mat4x4.hpp>

#include "core/Volume.h"
#include "core/WorldFrame.h"

namespace fluxel {

// `source` sampled at every point of `grid`: the point's world position is
// taken to the source's voxel coordinates by `worldToVoxel` (the inverse of
// voxelToWorld) and read with trilinear interpolation, as the renderers
// read voxels; points outside the source's box (half a voxel beyond its
// outer voxel centres) get the source's lowest value (0 for integer types),
// which no transfer function shows. The result has the source's type, the
// grid's spacing and the source's unit. When the grid's points fall on the
// source's voxel centres (the same spacing, an offset of whole voxels, no
// rotation) the voxels are copied exactly. Parallel over planes.
Volume resample(const Volume& source, const glm::dmat4& worldToVoxel, const WorldGrid& grid,
                unsigned threads = 0);

}  // namespace fluxel

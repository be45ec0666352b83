#pragma once

#include "core/Volume.h"

namespace fluxel {

// The volume at half its resolution along each axis: every voxel the mean
// of the 2 × 2 × 2 voxels it covers (of fewer along an odd axis's last
// voxel, which covers one), rounded to the nearest for integer types. An
// axis of one voxel stays one voxel. The spacing grows so that the box is
// the source's (a factor of exactly 2 along even axes); the unit is the
// source's. A level of a resolution pyramid: what a renderer reads for
// previews, where a sample spans two voxels anyway. Parallel over planes.
Volume halveResolution(const Volume& source, unsigned threads = 0);

}  // namespace fluxel

#pragma once

#include "core/Volume.h"

namespace fluxel {

// How the voxels of a block become one: their mean (intensities) or the
// most frequent of them (labels; of values equally frequent, the smallest).
enum class Reduction { Mean, Mode };

// The volume at half its resolution along x and y, and along z when
// `halveZ`: every voxel the reduction of the 2 × 2 (× 2) voxels it covers
// (of fewer along an odd axis's last voxel, which covers one), a mean
// rounded to the nearest (halves up) for integer types. An axis of one
// voxel stays one voxel. The spacing grows so that the box is the
// source's (a factor of exactly 2 along even axes); the unit is the
// source's. Planes are reduced on their own, so the halves of two slabs of
// an even number of planes are the halves of the slabs together: a
// pyramid's levels are made slab by slab. Parallel over planes.
Volume downsample(const Volume& source, Reduction reduction, bool halveZ, unsigned threads = 0);

// The mean of each 2 × 2 × 2 block, as above: a level of the renderers'
// resolution pyramid, what they read for previews, where a sample spans two
// voxels anyway.
Volume halveResolution(const Volume& source, unsigned threads = 0);

}  // namespace fluxel

#pragma once

// What a view draws of a pyramid (core/BrickSource.h): a box of one level,
// assembled from the bricks the cache holds (scene/BrickCache.h). Where a
// brick of that level has not arrived yet, the finest coarser one that has
// stands in for it (each of its voxels repeated over the voxels it covers),
// so the picture is whole at once and refines in place. A brick that
// could not be read is a hole of zeros, so that the damage shows, and its
// error is kept.
#include <cstddef>
#include <string>
#include <vector>

#include "core/BrickSource.h"
#include "core/Volume.h"
#include "scene/BrickCache.h"

namespace fluxel {

// A box of a level at a time point.
struct BrickRequest {
  std::size_t level = 0, frame = 0;
  VoxelBox box;  // in the level's voxels
};

// The whole of a level: the box of all its voxels.
VoxelBox wholeLevel(const BrickSource& source, std::size_t level);

// The bricks of every channel that cover the request's box at its level,
// those nearest the box's centre first.
std::vector<BrickKey> bricksFor(const BrickSource& source, const BrickRequest& request);

// What a view asks the cache for: the coarsest level whole first (small:
// it stands in for everything until finer bricks arrive), then the
// request's bricks, nearest the centre first.
std::vector<BrickKey> wantedFor(const BrickSource& source, const BrickRequest& request);

struct AssembledView {
  std::vector<Volume> channels;     // the box, at the level's spacing
  std::size_t fine = 0;             // bricks drawn at the request's level
  std::size_t coarse = 0;           // bricks a coarser level stands in for
  std::size_t missing = 0;          // bricks with nothing read yet (zeros)
  std::size_t failed = 0;           // bricks that could not be read (zeros)
  std::vector<std::string> errors;  // of the failed bricks (the first few)
  bool complete() const { return coarse == 0 && missing == 0 && failed == 0; }
  std::size_t bricks() const { return fine + coarse + missing + failed; }
};

// The request's box, from what `cache` holds now (it reads nothing).
AssembledView assemble(BrickCache& cache, const BrickRequest& request);

// The level to draw a view at: the coarsest whose voxels are no larger
// than `footprint` (the size a pixel covers, in the source's unit) along x
// and y, else level 0; then coarser while the box of that level that
// covers `box0` (a box of level 0) takes more than `maxBytes` (0: no
// bound) for all channels.
std::size_t levelForFootprint(const BrickSource& source, double footprint, const VoxelBox& box0,
                              std::size_t maxBytes);

// The box of `level` that covers `box0`, a box of level 0 (by the levels'
// extents: level voxels cover whole level-0 voxels).
VoxelBox boxAtLevel(const BrickSource& source, const VoxelBox& box0, std::size_t level);

}  // namespace fluxel

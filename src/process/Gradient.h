#pragma once

#include "core/Volume.h"
#include "process/Binning.h"
#include "process/Task.h"

namespace fluxel {

struct GradientOptions {
  // false: |∇v| in value units per unit of spacing (e.g. per µm);
  // true: the normalized gradient g of gradientNormalization().
  bool normalized = false;
  unsigned threads = 0;  // 0 = all hardware threads
};

// The gradient magnitude at every voxel as a new float32 volume (same
// extent, spacing, unit): central differences divided by the voxel spacing,
// (v(x+1) − v(x−1)) / (2·sx) and so on, one-sided at the edges, 0 along an
// axis one voxel thick; computed in double, as numpy.gradient does, and
// rounded to float once. Throws Cancelled when the task is cancelled.
Volume gradientMagnitude(const Volume& volume, const GradientOptions& options = {},
                         TaskSpan task = {});

// The factor that makes |∇v| the normalized gradient of the transfer
// function's boundary control and of the 2D histogram:
//
//   g = min(1, |∇v| · factor),  factor = min(spacing) / valueSpan(type, range)
//
// that is, the gradient in units of the full value span per smallest voxel
// step: a jump over the whole span from one voxel to the next gives g = 0.5
// (central differences spread it over two voxels), real boundaries of
// confocal data lie around 0.02–0.3 and sensor noise below them. It depends
// only on the type, value range and spacing, so the renderer computes the
// same g on the GPU. 0 when all voxels are equal.
double gradientNormalization(VoxelType type, ValueRange range, const glm::dvec3& spacing);

}  // namespace fluxel

#pragma once

#include "core/Volume.h"
#include "process/Task.h"

namespace fluxel {

struct AutoLevelsOptions {
  // low = background level + this many standard deviations of its noise:
  // 3 leaves about one background voxel in 700 above low.
  double noiseSigmas = 3.0;
  // high = this percentile of the voxels above low, so that the brightest
  // structures, and not the count of dark voxels, decide it.
  double highPercentile = 99.5;
  unsigned threads = 0;  // 0 = all hardware threads
};

// A channel's display range in voxel units, the value shown as 0 (low) and
// as 1 (high), chosen so that the background noise floor falls below low.
struct AutoLevels {
  double low = 0.0, high = 1.0;
  // What low was derived from: the background level and its noise σ.
  double background = 0.0, noise = 0.0;
};

// Auto levels from percentiles of a fine histogram (one bin a value for
// uint8 and uint16, 4096 bins over the value range for float32):
//
// - the background is the fullest bin at or below the median (confocal
//   stacks are mostly dark; dense channels still have their dark peak there);
// - the voxels below the background peak are background only, so the values
//   at 31.73 % and 4.55 % of their count are μ − σ and μ − 2σ of its
//   (Gaussian) noise, whatever the share of foreground: σ is their distance,
//   μ the first plus σ;
// - when the peak is the lowest value present (noise clipped at zero), the
//   lower half is missing and σ comes, more roughly, from the half width at
//   half height of the peak's upper side;
// - low = μ + noiseSigmas · σ, high = highPercentile of the voxels above low
//   (the largest value when none are), never below low plus one bin.
//
// Non-finite float voxels are ignored. Throws Cancelled when cancelled.
AutoLevels autoLevels(const Volume& volume, const AutoLevelsOptions& options = {},
                      TaskSpan task = {});

}  // namespace fluxel

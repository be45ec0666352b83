#pragma once

#include <string>

#include "core/Image.h"

namespace fluxel::test {

// Difference of two renders, in 8-bit units over the RGB channels.
struct ImageDiff {
  double mean = 0.0;  // mean absolute difference
  double p99 = 0.0;   // 99th percentile of the per-pixel maximum difference
  int max = 0;        // largest difference
};

ImageDiff compareImages(const Image& a, const Image& b);

// The tolerance of GL against the CPU reference, documented in
// docs/rendering.md: mean ≤ 1.5, 99th percentile ≤ 12 (the rasterizer's
// texture filtering and float order differ slightly from the reference; a
// wrong formula moves most pixels by far more).
bool withinRenderTolerance(const ImageDiff& d);

// Writes a.png, b.png and diff.png (amplified ×8) for a failing comparison
// under the test output folder and returns the folder.
std::string writeFailureImages(const std::string& name, const Image& a, const Image& b);

}  // namespace fluxel::test

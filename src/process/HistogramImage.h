#pragma once

#include <glm/vec3.hpp>

#include "core/Image.h"
#include "process/Histogram.h"

namespace fluxel {

// The joint histogram as a kHistogramBins² picture: intensity from left to
// right, normalized gradient from bottom to top, each pixel `color` scaled
// by log(1 + count) / log(1 + largest count), so the few boundary voxels
// show beside the millions of background ones. Empty bins are black.
Image histogramImage(const Histogram2D& histogram, const glm::vec3& color = {1.0f, 1.0f, 1.0f});

}  // namespace fluxel

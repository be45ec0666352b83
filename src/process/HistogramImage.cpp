#include "process/HistogramImage.h"

#include <algorithm>
#include <cmath>

namespace fluxel {

Image histogramImage(const Histogram2D& histogram, const glm::vec3& color) {
  Image image(kHistogramBins, kHistogramBins);
  const std::uint64_t largest =
      histogram.counts.empty()
          ? 0
          : *std::max_element(histogram.counts.begin(), histogram.counts.end());
  const double scale = largest > 0 ? 1.0 / std::log1p(static_cast<double>(largest)) : 0.0;
  for (std::size_t g = 0; g < kHistogramBins; ++g) {
    for (std::size_t i = 0; i < kHistogramBins; ++i) {
      const double level = std::log1p(static_cast<double>(histogram.at(i, g))) * scale;
      std::uint8_t* p = image.pixel(i, kHistogramBins - 1 - g);
      for (int c = 0; c < 3; ++c) {
        const double v = std::clamp(static_cast<double>(color[c]), 0.0, 1.0) * level;
        p[c] = static_cast<std::uint8_t>(std::lround(255.0 * v));
      }
      p[3] = 255;
    }
  }
  return image;
}

}  // namespace fluxel

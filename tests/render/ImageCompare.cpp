#include "render/ImageCompare.h"

#include <algorithm>
#include <cstdlib>
#include <vector>

#include "io/PngFile.h"
#include "support/TestSupport.h"

namespace fluxel::test {

ImageDiff compareImages(const Image& a, const Image& b) {
  ImageDiff d;
  if (a.width != b.width || a.height != b.height) {
    d.mean = d.p99 = 255;
    d.max = 255;
    return d;
  }
  std::vector<int> perPixel(a.width * a.height);
  double sum = 0;
  for (std::size_t i = 0; i < perPixel.size(); ++i) {
    int m = 0;
    for (int k = 0; k < 3; ++k) {
      const int diff = std::abs(int(a.rgba[i * 4 + k]) - int(b.rgba[i * 4 + k]));
      sum += diff;
      m = std::max(m, diff);
    }
    perPixel[i] = m;
  }
  d.mean = sum / (3.0 * static_cast<double>(perPixel.size()));
  std::sort(perPixel.begin(), perPixel.end());
  d.max = perPixel.back();
  d.p99 = perPixel[static_cast<std::size_t>(0.99 * static_cast<double>(perPixel.size() - 1))];
  return d;
}

bool withinRenderTolerance(const ImageDiff& d) {
  return d.mean <= 1.5 && d.p99 <= 12;
}

std::string writeFailureImages(const std::string& name, const Image& a, const Image& b) {
  const auto dir = scratchDir("render-failures/" + name);
  writePng(a, dir / "a.png");
  writePng(b, dir / "b.png");
  if (a.width == b.width && a.height == b.height) {
    Image diff(a.width, a.height);
    for (std::size_t i = 0; i < a.rgba.size(); ++i) {
      diff.rgba[i] = (i % 4 == 3) ? 255
                                  : static_cast<std::uint8_t>(std::min(
                                        255, 8 * std::abs(int(a.rgba[i]) - int(b.rgba[i]))));
    }
    writePng(diff, dir / "diff.png");
  }
  return dir.string();
}

}  // namespace fluxel::test

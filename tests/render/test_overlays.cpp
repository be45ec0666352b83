// The view's overlays: a scale bar whose length is the projected length of
// its label, axes that run as the voxel axes do, a bounding box on the
// volume's corners, and tiles that join into the whole frame's pixels.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "render/CpuRenderer.h"
#include "render/ImageCompare.h"
#include "render/Overlays.h"
#include "render/cpu/CpuRayCaster.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

// A volume that draws nothing (all below `low`), so only overlays show.
Volume emptyVolume(Extent e, glm::dvec3 spacing = glm::dvec3(1.0)) {
  Volume v = Volume::allocate(VoxelType::UInt8, e);
  std::fill(v.voxels<std::uint8_t>().begin(), v.voxels<std::uint8_t>().end(), std::uint8_t{0});
  v.setSpacing(spacing);
  v.setUnit("µm");
  return v;
}

FrameRequest request(const Volume& v, std::size_t width, std::size_t height) {
  FrameRequest r;
  r.width = width;
  r.height = height;
  r.jitter = false;
  r.view.camera.projection = Projection::Orthographic;
  ChannelSettings s;
  s.rangeMin = 0.0f;
  s.rangeMax = 255.0f;
  r.channels = {{&v, s}};
  return r;
}

bool isWhite(const Image& im, std::size_t x, std::size_t y) {
  const std::uint8_t* p = &im.rgba[(y * im.width + x) * 4];
  return p[0] > 240 && p[1] > 240 && p[2] > 240;
}

TEST(Overlays, ScaleBarLengthsAreRoundAndNearAFifthOfTheFrame) {
  EXPECT_DOUBLE_EQ(scaleBarLength(0.433, 400), 50.0);  // a fifth is 34.6
  EXPECT_DOUBLE_EQ(scaleBarLength(1.0, 1000), 200.0);
  EXPECT_DOUBLE_EQ(scaleBarLength(0.01, 500), 1.0);
  EXPECT_DOUBLE_EQ(scaleBarLength(0.0, 500), 0.0);
  EXPECT_EQ(scaleBarLabel(50.0, "µm"), "50 µm");
  EXPECT_EQ(scaleBarLabel(0.5, "mm"), "0.5 mm");
  EXPECT_EQ(scaleBarLabel(20.0, ""), "20 voxels");
}

TEST(Overlays, TheScaleBarIsAsLongAsItsLabelSays) {
  // 100 µm cube, orthographic, zoom 1: the bounding sphere's radius (86.6
  // µm) spans half the 400-pixel height, 2.309 pixels per µm; the bar is
  // 50 µm, 115.5 pixels.
  for (const glm::dvec3 spacing : {glm::dvec3(1.0), glm::dvec3(2.0, 2.0, 2.0)}) {
    const std::size_t n = spacing.x == 1.0 ? 100 : 50;
    const Volume v = emptyVolume({n, n, n}, spacing);
    FrameRequest r = request(v, 400, 400);
    r.view.scaleBar = true;
    r.view.camera.rotation = {20.0f, 35.0f, 0.0f};  // length in the screen plane
    const Image image = CpuRenderer().render(r);
    // The longest white run of any row near the bottom is the bar.
    std::size_t longest = 0;
    for (std::size_t y = 300; y < 400; ++y) {
      std::size_t run = 0;
      for (std::size_t x = 0; x < 400; ++x) {
        run = isWhite(image, x, y) ? run + 1 : 0;
        longest = std::max(longest, run);
      }
    }
    EXPECT_NEAR(static_cast<double>(longest), 50.0 * 200.0 / (50.0 * std::sqrt(3.0)), 1.5);
  }
}

TEST(Overlays, AxesRunAsTheVoxelAxesOnScreen) {
  // Seen from +z (the default), x runs right and y down the screen as in
  // Fiji; z points at the viewer, so it is a dot at the origin.
  const Volume v = emptyVolume({20, 20, 20});
  FrameRequest r = request(v, 300, 300);
  r.view.axes = true;
  const Image image = CpuRenderer().render(r);
  auto count = [&](std::size_t x0, std::size_t x1, std::size_t y0, std::size_t y1, int channel) {
    std::size_t n = 0;
    for (std::size_t y = y0; y < y1; ++y) {
      for (std::size_t x = x0; x < x1; ++x) {
        const std::uint8_t* p = &image.rgba[(y * 300 + x) * 4];
        const int others = (p[0] + p[1] + p[2] - p[channel]) / 2;
        n += p[channel] > 200 && others < 120 ? 1 : 0;
      }
    }
    return n;
  };
  // The origin sits at (margin + length) from the lower left corner: 37, 263.
  EXPECT_GT(count(40, 70, 258, 268, 0), 20u);  // red to the right
  EXPECT_EQ(count(0, 34, 258, 268, 0), 0u);    // not to the left
  EXPECT_GT(count(32, 42, 266, 290, 1), 20u);  // green downwards
  EXPECT_EQ(count(32, 42, 230, 258, 1), 0u);   // not upwards
  // Turned a quarter about y (the +x view): z now runs across the screen.
  r.view.camera.rotation = {0.0f, -90.0f, 0.0f};
  const Image turned = CpuRenderer().render(r);
  std::size_t blue = 0;
  for (std::size_t y = 258; y < 268; ++y) {
    for (std::size_t x = 0; x < 90; ++x) {
      const std::uint8_t* p = &turned.rgba[(y * 300 + x) * 4];
      blue += p[2] > 200 && p[0] < 150 ? 1 : 0;
    }
  }
  EXPECT_GT(blue, 20u);
}

TEST(Overlays, TheBoundingBoxFramesTheVolume) {
  // Face on and orthographic the box is a square of side 2 · 10 / (10√3) of
  // the half-height: its outline, and nothing outside it.
  const Volume v = emptyVolume({20, 20, 20});
  FrameRequest r = request(v, 200, 200);
  r.view.boundingBox = true;
  const Image image = CpuRenderer().render(r);
  const double half = 100.0 / std::sqrt(3.0);  // 57.7 pixels
  std::size_t inside = 0, outside = 0;
  for (std::size_t y = 0; y < 200; ++y) {
    for (std::size_t x = 0; x < 200; ++x) {
      if (image.rgba[(y * 200 + x) * 4] < 60)
        continue;
      const double dx = std::abs(static_cast<double>(x) + 0.5 - 100.0);
      const double dy = std::abs(static_cast<double>(y) + 0.5 - 100.0);
      (std::abs(std::max(dx, dy) - half) < 2.5 ? inside : outside) += 1;
    }
  }
  EXPECT_GT(inside, 4u * 100u);  // four sides of about 115 pixels
  EXPECT_EQ(outside, 0u);
  // Nothing asked, nothing drawn.
  r.view.boundingBox = false;
  const Image plain = CpuRenderer().render(r);
  std::size_t lit = 0;
  for (std::size_t p = 0; p < 200 * 200; ++p)
    lit += plain.rgba[p * 4] + plain.rgba[p * 4 + 1] + plain.rgba[p * 4 + 2];
  EXPECT_EQ(lit, 0u);
}

TEST(Overlays, TheMarkerSitsOnItsVoxel) {
  // 20³ voxels of 1 µm seen face on, orthographic: 100 / (10√3) = 5.77
  // pixels per µm from the centre of the 200-pixel frame; voxel (i, j)'s
  // centre at x = i + 0.5 − 10 µm, y = 10 − (j + 0.5) µm.
  const Volume v = emptyVolume({20, 20, 20});
  FrameRequest r = request(v, 200, 200);
  const double perUnit = 100.0 / (10.0 * std::sqrt(3.0));
  for (const glm::vec3 voxel : {glm::vec3(10, 10, 10), glm::vec3(2, 3, 10), glm::vec3(17, 15, 4)}) {
    r.marker = voxel;
    const Image image = CpuRenderer().render(r);
    const double px = 100.0 + (voxel.x + 0.5 - 10.0) * perUnit - 0.5;
    const double py = 100.0 - (10.0 - (voxel.y + 0.5)) * perUnit - 0.5;
    bool found = false;
    for (long dy = -1; dy <= 1; ++dy) {
      for (long dx = -1; dx <= 1; ++dx) {
        const auto x = static_cast<std::size_t>(std::lround(px) + dx);
        const auto y = static_cast<std::size_t>(std::lround(py) + dy);
        const std::uint8_t* p = &image.rgba[(y * 200 + x) * 4];
        found = found || (p[0] > 200 && p[1] > 180 && p[2] < 60);
      }
    }
    EXPECT_TRUE(found) << voxel.x << "," << voxel.y << "," << voxel.z;
  }
  r.marker.reset();
  const Image none = CpuRenderer().render(r);
  EXPECT_EQ(*std::max_element(none.rgba.begin(), none.rgba.end()), 255);  // alpha only
  std::size_t lit = 0;
  for (std::size_t p = 0; p < 200 * 200; ++p)
    lit += none.rgba[p * 4];
  EXPECT_EQ(lit, 0u);
}

TEST(Overlays, TilesJoinIntoTheWholeFrame) {
  Volume v = Volume::allocate(VoxelType::UInt8, {24, 20, 16});
  for (std::size_t i = 0; i < v.voxels<std::uint8_t>().size(); ++i)
    v.voxels<std::uint8_t>()[i] = static_cast<std::uint8_t>((i * 37) % 251);
  v.setUnit("µm");
  FrameRequest r = request(v, 130, 90);
  r.view.scaleBar = r.view.axes = r.view.boundingBox = true;
  r.marker = glm::vec3(5.0f, 12.0f, 7.0f);
  r.view.camera.rotation = {25.0f, -40.0f, 10.0f};
  r.view.camera.projection = Projection::Perspective;
  CpuRayCaster caster;
  const Image whole = caster.render(r);
  Image joined(130, 90);
  for (std::size_t y0 = 0; y0 < 90; y0 += 32) {
    for (std::size_t x0 = 0; x0 < 130; x0 += 32) {
      FrameRequest t = r;
      t.region = {x0, y0, std::min<std::size_t>(32, 130 - x0), std::min<std::size_t>(32, 90 - y0)};
      const Image tile = caster.render(t);
      for (std::size_t y = 0; y < tile.height; ++y) {
        std::copy_n(&tile.rgba[y * tile.width * 4], tile.width * 4,
                    &joined.rgba[((y0 + y) * 130 + x0) * 4]);
      }
    }
  }
  EXPECT_EQ(test::compareImages(whole, joined).max, 0);
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

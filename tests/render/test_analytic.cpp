// Checks with answers known without a renderer: exact MIP, separable RGB
// composites, layer order, and the [low, high] window.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>

#include <glm/geometric.hpp>

#include "render/CpuRenderer.h"
#include "render/ImageCompare.h"
#include "render/RenderTestSupport.h"
#include "render/cpu/CpuRayCaster.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

Volume randomVolume(Extent e, unsigned seed) {
  Volume v = Volume::allocate(VoxelType::UInt8, e);
  std::mt19937 rng(seed);
  for (auto& x : v.voxels<std::uint8_t>())
    x = static_cast<std::uint8_t>(rng() % 256);
  return v;
}

// A ramp transfer function that maps intensity to itself: white, opaque,
// no shading, the whole range.
ChannelSettings identity() {
  ChannelSettings s;
  s.color = {1, 1, 1};
  s.alpha = 1.0f;
  s.low = 0.0f;
  s.high = 1.0f;
  s.offset = 1.0f;
  s.gamma = 1.0f;
  s.shading = false;
  s.rangeMin = 0.0f;
  s.rangeMax = 255.0f;
  return s;
}

// An orthographic +z view whose pixels fall on voxel centres.
FrameRequest axisAligned(const Volume& v) {
  FrameRequest r;
  r.width = v.extent().x;
  r.height = v.extent().y;
  r.jitter = false;
  r.view.camera.projection = Projection::Orthographic;
  const glm::vec3 size(v.extent().x, v.extent().y, v.extent().z);
  r.view.camera.zoom = glm::length(size) / size.y;
  return r;
}

using test::Engine;

class Analytic : public ::testing::TestWithParam<Engine> {
 protected:
  Image render(const FrameRequest& r) {
    switch (GetParam()) {
      case Engine::Gl:
        return test::glRenderer().render(r);
      case Engine::CpuRayCaster:
        return CpuRayCaster().render(r);
      case Engine::Reference:
        break;
    }
    return CpuRenderer().render(r);
  }
};

TEST_P(Analytic, OrthographicAxisAlignedMipIsTheExactMaxProjection) {
  const Volume v = randomVolume({24, 20, 12}, 3);
  FrameRequest r = axisAligned(v);
  ChannelSettings s = identity();
  s.mip = true;
  r.channels = {{&v, s}};
  const Image image = render(r);
  int worst = 0;
  for (std::size_t y = 0; y < 20; ++y) {
    for (std::size_t x = 0; x < 24; ++x) {
      int expected = 0;
      for (std::size_t z = 0; z < 12; ++z)
        expected = std::max(expected, int(v.valueAt(x, y, z)));
      worst = std::max(worst, std::abs(int(image.pixel(x, y)[0]) - expected));
    }
  }
  EXPECT_LE(worst, 1);
}

// A coarser level of a pyramid (twice the spacing, half the voxels) of
// uniform data looks like the finest when its opacity is measured against
// the finest spacing (FrameRequest::opacitySpacing); measured against its
// own voxels, as for data at their own finest, it is far dimmer.
TEST_P(Analytic, ACoarserLevelWithTheFinestOpacitySpacingLooksLikeTheFinest) {
  Volume fine = Volume::allocate(VoxelType::UInt8, {32, 32, 32});
  Volume coarse = Volume::allocate(VoxelType::UInt8, {16, 16, 16});
  std::fill(fine.voxels<std::uint8_t>().begin(), fine.voxels<std::uint8_t>().end(), 120);
  std::fill(coarse.voxels<std::uint8_t>().begin(), coarse.voxels<std::uint8_t>().end(), 120);
  coarse.setSpacing({2.0, 2.0, 2.0});
  ChannelSettings s = identity();
  s.alpha = 0.05f;
  FrameRequest r = axisAligned(fine);
  r.channels = {{&fine, s}};
  const Image expected = render(r);
  r.channels = {{&coarse, s}};
  const Image own = render(r);
  r.opacitySpacing = 1.0f;
  const Image measured = render(r);
  const auto centre = [](const Image& i) { return static_cast<int>(i.pixel(16, 16)[0]); };
  EXPECT_GT(centre(expected), 60);
  EXPECT_LE(std::abs(centre(measured) - centre(expected)), 2)
      << centre(measured) << " against " << centre(expected);
  EXPECT_LT(centre(own), centre(expected) - 15) << centre(own) << " against " << centre(expected);
  EXPECT_LE(test::compareImages(measured, expected).mean, 2.0);
}

TEST_P(Analytic, CompositeOfPureRgbChannelsSeparatesIntoSingleChannelRenders) {
  const Volume a = randomVolume({20, 20, 10}, 1), b = randomVolume({20, 20, 10}, 2),
               c = randomVolume({20, 20, 10}, 4);
  FrameRequest r;
  r.width = r.height = 48;
  r.view.mode = RenderMode::Composite;
  r.view.camera.rotation = {20, 35, 0};
  const glm::vec3 colours[] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const Volume* volumes[] = {&a, &b, &c};
  for (int i = 0; i < 3; ++i) {
    ChannelSettings s = identity();
    s.color = colours[i];
    s.alpha = 0.3f;
    s.shading = true;
    r.channels.push_back({volumes[i], s});
  }
  const Image all = render(r);
  ASSERT_GT(*std::max_element(all.rgba.begin(), all.rgba.end() - 1), 100);
  for (int i = 0; i < 3; ++i) {
    FrameRequest one = r;
    for (int j = 0; j < 3; ++j)
      one.channels[j].settings.visible = (i == j);
    const Image single = render(one);
    int worst = 0;
    for (std::size_t p = 0; p < 48 * 48; ++p) {
      worst = std::max(worst, std::abs(int(all.rgba[p * 4 + i]) - int(single.rgba[p * 4 + i])));
    }
    EXPECT_LE(worst, 1) << "channel " << i;
  }
}

TEST_P(Analytic, LayeredOrderDecidesWhichChannelShows) {
  // Two opaque overlapping slabs filling the view: red and green.
  Volume red = Volume::zeros(VoxelType::UInt8, {16, 16, 16});
  Volume green = Volume::zeros(VoxelType::UInt8, {16, 16, 16});
  for (auto& x : red.voxels<std::uint8_t>())
    x = 255;
  for (auto& x : green.voxels<std::uint8_t>())
    x = 255;
  FrameRequest r = axisAligned(red);
  r.view.mode = RenderMode::Layered;
  ChannelSettings s = identity();
  s.color = {1, 0, 0};
  r.channels.push_back({&red, s});
  s.color = {0, 1, 0};
  r.channels.push_back({&green, s});
  r.view.layerOrder = {0, 1};  // green on top
  const Image greenTop = render(r);
  r.view.layerOrder = {1, 0};  // red on top
  const Image redTop = render(r);
  const std::uint8_t* g = greenTop.pixel(8, 8);
  const std::uint8_t* rd = redTop.pixel(8, 8);
  SCOPED_TRACE(::testing::Message() << "green top " << int(g[0]) << "," << int(g[1]) << "; red top "
                                    << int(rd[0]) << "," << int(rd[1]));
  EXPECT_GT(g[1], 200);
  EXPECT_LT(g[0], 30);
  EXPECT_GT(rd[0], 200);
  EXPECT_LT(rd[1], 30);
}

TEST_P(Analytic, VoxelsOutsideLowHighNeverContribute) {
  // A bright cube (250), a dim cube (60) and empty space.
  Volume both = Volume::zeros(VoxelType::UInt8, {24, 24, 24});
  Volume brightOnly = Volume::zeros(VoxelType::UInt8, {24, 24, 24});
  for (std::size_t z = 4; z < 20; ++z) {
    for (std::size_t y = 4; y < 20; ++y) {
      for (std::size_t x = 2; x < 22; ++x) {
        const bool bright = x < 11;
        const std::uint8_t value = bright ? 250 : (x > 12 ? 60 : 0);
        both.voxels<std::uint8_t>()[both.index(x, y, z)] = value;
        if (bright)
          brightOnly.voxels<std::uint8_t>()[both.index(x, y, z)] = value;
      }
    }
  }
  FrameRequest r;
  r.width = r.height = 40;
  r.view.camera.rotation = {25, -30, 0};
  ChannelSettings s = identity();
  s.alpha = 0.5f;
  // Without shading: with it, a voxel outside the window still bends the
  // gradient (the normal) of a visible neighbour, as it should.
  s.shading = false;
  s.low = 0.4f;  // 60/255 = 0.235 is below
  r.channels = {{&both, s}};
  const Image withDim = render(r);
  r.channels = {{&brightOnly, s}};
  const Image without = render(r);
  EXPECT_GT(withDim.pixel(20, 20)[0], 50);  // the bright cube shows
  EXPECT_EQ(test::compareImages(withDim, without).max, 0);

  // Above high: nothing at all shows, MIP included. (A uniform volume, since
  // interpolation across an edge passes through every value in between.)
  Volume uniform = Volume::zeros(VoxelType::UInt8, {24, 24, 24});
  for (auto& x : uniform.voxels<std::uint8_t>())
    x = 250;
  s.high = 0.9f;  // 250/255 = 0.98 is above
  for (bool mip : {false, true}) {
    s.mip = mip;
    r.channels = {{&uniform, s}};
    const Image image = render(r);
    EXPECT_EQ(*std::max_element(image.rgba.begin(), image.rgba.end()), 255);  // alpha only
    std::size_t lit = 0;
    for (std::size_t p = 0; p < 40 * 40; ++p)
      lit += image.rgba[p * 4] + image.rgba[p * 4 + 1];
    EXPECT_EQ(lit, 0u) << (mip ? "mip" : "composited");
  }
}

// Zoom 1 fits the bounding sphere in the frame's shorter direction: a cube
// seen face on in a portrait frame is whole, with background on both sides.
TEST_P(Analytic, ZoomOneFitsPortraitAndLandscapeFrames) {
  Volume v = Volume::allocate(VoxelType::UInt8, {16, 16, 16});
  std::fill(v.voxels<std::uint8_t>().begin(), v.voxels<std::uint8_t>().end(), std::uint8_t{255});
  ChannelSettings s = identity();
  s.mip = true;
  for (const auto& [width, height] : {std::pair<std::size_t, std::size_t>{60, 120}, {120, 60}}) {
    FrameRequest r;
    r.width = width;
    r.height = height;
    r.jitter = false;
    r.view.camera.projection = Projection::Orthographic;
    r.channels = {{&v, s}};
    const Image image = render(r);
    // The cube's face spans half its side over the sphere's radius of the
    // shorter side: 8 / (8√3) of 30 pixels either way of the centre.
    const std::size_t shorter = std::min(width, height);
    const double expected =
        2.0 * 8.0 / (8.0 * std::sqrt(3.0)) * (static_cast<double>(shorter) / 2.0);
    std::size_t litColumns = 0, litRows = 0;
    for (std::size_t x = 0; x < width; ++x) {
      bool lit = false;
      for (std::size_t y = 0; y < height; ++y)
        lit = lit || image.rgba[(y * width + x) * 4] > 128;
      litColumns += lit ? 1 : 0;
    }
    for (std::size_t y = 0; y < height; ++y) {
      bool lit = false;
      for (std::size_t x = 0; x < width; ++x)
        lit = lit || image.rgba[(y * width + x) * 4] > 128;
      litRows += lit ? 1 : 0;
    }
    EXPECT_NEAR(static_cast<double>(litColumns), expected, 2.0) << width << "×" << height;
    EXPECT_NEAR(static_cast<double>(litRows), expected, 2.0) << width << "×" << height;
  }
}

INSTANTIATE_TEST_SUITE_P(Renderers, Analytic,
                         ::testing::Values(Engine::Reference, Engine::Gl, Engine::CpuRayCaster),
                         test::engineTestName);

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

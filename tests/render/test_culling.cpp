// Culling and region looks in every renderer: a culled channel is drawn as
// if its culled voxels were 0, and the parts of a channel with regions draw
// as one layer, each in its own look, without bleeding into the others.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>

#include <glm/geometric.hpp>

#include "core/Error.h"
#include "render/CpuRenderer.h"
#include "render/ImageCompare.h"
#include "render/MaskedVolumes.h"
#include "render/RenderTestSupport.h"
#include "render/cpu/CpuRayCaster.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

using test::Engine;

std::unique_ptr<Renderer> makeRenderer(Engine engine, bool skipping) {
  switch (engine) {
    case Engine::Gl:
      return nullptr;  // the shared one (test::glRenderer), or one with options
    case Engine::CpuRayCaster: {
      CpuRayCasterOptions o;
      o.emptySpaceSkipping = skipping;
      return std::make_unique<CpuRayCaster>(o);
    }
    case Engine::Reference:
      break;
  }
  return std::make_unique<CpuRenderer>();
}

// 1 outside a ball (voxel coordinates), 0 inside.
Volume outsideBall(Extent e, glm::vec3 centre, float radius, const glm::vec3& spacing) {
  Volume keep = Volume::allocate(VoxelType::UInt8, e);
  auto k = keep.voxels<std::uint8_t>();
  for (std::size_t z = 0; z < e.z; ++z) {
    for (std::size_t y = 0; y < e.y; ++y) {
      for (std::size_t x = 0; x < e.x; ++x) {
        const glm::vec3 d = (glm::vec3(x, y, z) - centre) * spacing;
        k[keep.index(x, y, z)] = glm::length(d) < radius ? 0 : 1;
      }
    }
  }
  return keep;
}

// The data with the voxels where `keep` is 0 set to 0: what culling must
// look like, made here without the renderers' code.
Volume zeroedWhere(const Volume& data, const Volume& keep) {
  Volume out = data.clone();
  auto k = keep.voxels<std::uint8_t>();
  visitVoxelType(out.type(), [&](auto tag) {
    using T = decltype(tag);
    auto v = out.voxels<T>();
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (k[i] == 0)
        v[i] = T{};
    }
  });
  return out;
}

Volume inverted(const Volume& keep) {
  Volume out = keep.clone();
  for (auto& x : out.voxels<std::uint8_t>())
    x = x != 0 ? 0 : 1;
  return out;
}

const char* modeName(RenderMode m) {
  return m == RenderMode::Layered       ? "layered"
         : m == RenderMode::DepthSorted ? "depth"
                                        : "composite";
}

class Culling : public ::testing::TestWithParam<Engine> {
 protected:
  Image render(const FrameRequest& r, bool skipping = true) {
    if (GetParam() == Engine::Gl) {
      if (skipping)
        return test::glRenderer().render(r);
      test::glContext().makeCurrent();
      GlRendererOptions o;
      o.emptySpaceSkipping = false;
      GlRenderer gl(o);
      return gl.render(r);
    }
    return makeRenderer(GetParam(), skipping)->render(r);
  }
};

TEST_P(Culling, CulledChannelsLookLikeDataZeroedThereInEveryMode) {
  const Dataset& sample = test::smallSample();
  const Extent e = sample.extent();
  const glm::vec3 spacing(sample.spacing());
  // A ball in the middle hides channels 0 and 2 inside it; channel 1 is
  // hidden outside another ball instead.
  const Volume inside = outsideBall(e, glm::vec3(24, 22, 10), 9.0f, spacing);
  const Volume outside = inverted(outsideBall(e, glm::vec3(20, 20, 8), 8.0f, spacing));
  const Volume* keeps[] = {&inside, &outside, &inside};
  std::vector<Volume> zeroed;
  for (std::size_t c = 0; c < 3; ++c)
    zeroed.push_back(zeroedWhere(sample.volume(c), *keeps[c]));

  for (RenderMode mode : {RenderMode::DepthSorted, RenderMode::Layered, RenderMode::Composite}) {
    FrameRequest culled = test::smallSampleRequest(64, 64, {25, 35, 0});
    culled.view.mode = mode;
    culled.jitter = false;
    FrameRequest expected = culled;
    FrameRequest whole = culled;
    for (std::size_t c = 0; c < 3; ++c) {
      culled.channels[c].keep = keeps[c];
      expected.channels[c].volume = &zeroed[c];
    }
    const Image a = render(culled);
    const Image b = render(expected);
    const test::ImageDiff d = test::compareImages(a, b);
    EXPECT_LE(d.max, 1) << modeName(mode) << ": mean " << d.mean << ", max " << d.max << " in "
                        << test::writeFailureImages(std::string("culled-") + modeName(mode), a, b);
    // The culled picture differs from the whole one: the test can fail.
    const test::ImageDiff changed = test::compareImages(a, render(whole));
    EXPECT_GT(changed.mean, 0.5) << modeName(mode);
    EXPECT_GT(changed.max, 40) << modeName(mode);
    if (GetParam() != Engine::Reference) {  // the reference skips nothing
      const test::ImageDiff s = test::compareImages(a, render(culled, false));
      EXPECT_LE(s.max, 1) << modeName(mode) << ": skipping changed the picture";
    }
  }
}

// Two halves of a uniform block, each region of one channel in its own
// colour: seen along z, each pixel shows exactly its half's colour at the
// analytic opacity of the samples along its ray.
TEST_P(Culling, TwoRegionsOfOneChannelShowTheirOwnColoursExactly) {
  const Extent e{8, 6, 8};
  Volume block = Volume::allocate(VoxelType::UInt8, e);
  for (auto& v : block.voxels<std::uint8_t>())
    v = 255;
  Volume left = Volume::zeros(VoxelType::UInt8, e);
  for (std::size_t z = 0; z < e.z; ++z) {
    for (std::size_t y = 0; y < e.y; ++y) {
      for (std::size_t x = 0; x < e.x / 2; ++x)
        left.voxels<std::uint8_t>()[left.index(x, y, z)] = 1;
    }
  }
  const Volume right = inverted(left);
  ChannelSettings s;
  s.alpha = 0.3f;
  s.low = 0.0f;
  s.high = 1.0f;
  s.offset = 1.0f;
  s.shading = false;
  s.rangeMax = 255.0f;
  for (RenderMode mode : {RenderMode::DepthSorted, RenderMode::Layered, RenderMode::Composite}) {
    FrameRequest r;
    r.width = e.x;
    r.height = e.y;
    r.jitter = false;
    r.view.mode = mode;
    r.view.camera.projection = Projection::Orthographic;
    const glm::vec3 size(e.x, e.y, e.z);
    r.view.camera.zoom = glm::length(size) / size.y;
    ChannelSettings red = s, green = s;
    red.color = {1, 0, 0};
    green.color = {0, 1, 0};
    r.channels.push_back({&block, red, &left, 0});
    r.channels.push_back({&block, green, &right, 0});
    const Image image = render(r);
    // Eight samples at voxel centres, each of opacity 0.3.
    const double expected = 255.0 * (1.0 - std::pow(0.7, 8.0));
    for (std::size_t y = 0; y < e.y; ++y) {
      for (std::size_t x = 0; x < e.x; ++x) {
        const std::uint8_t* p = image.pixel(x, y);
        const bool isLeft = x < e.x / 2;
        EXPECT_NEAR(p[0], isLeft ? expected : 0.0, 2.0) << modeName(mode) << " x " << x;
        EXPECT_NEAR(p[1], isLeft ? 0.0 : expected, 2.0) << modeName(mode) << " x " << x;
        EXPECT_LE(p[2], 1) << modeName(mode);
      }
    }
  }
}

// Region looks on the sample: every renderer draws them as the reference
// does.
// The reference is the oracle here: the other two renderers only.
class RegionLooks : public Culling {};

TEST_P(RegionLooks, MatchTheReference) {
  const Dataset& sample = test::smallSample();
  const Extent e = sample.extent();
  const Volume ball =
      inverted(outsideBall(e, glm::vec3(24, 22, 10), 10.0f, glm::vec3(sample.spacing())));
  const Volume rest = inverted(ball);
  for (RenderMode mode : {RenderMode::DepthSorted, RenderMode::Layered, RenderMode::Composite}) {
    FrameRequest r = test::smallSampleRequest(64, 64, {20, -30, 0});
    r.view.mode = mode;
    // Channel 1 is drawn in its own look outside the ball and in yellow,
    // brighter and more opaque inside it; the others as they are.
    std::vector<RenderChannel> channels;
    for (std::size_t c = 0; c < r.channels.size(); ++c) {
      RenderChannel own = r.channels[c];
      own.layer = static_cast<std::ptrdiff_t>(c);
      if (c != 1) {
        channels.push_back(own);
        continue;
      }
      own.keep = &rest;
      RenderChannel inBall = own;
      inBall.keep = &ball;
      inBall.settings.color = {1, 1, 0};
      inBall.settings.luminance = 1.5f;
      inBall.settings.alpha = 0.9f;
      channels.push_back(own);
      channels.push_back(inBall);
    }
    r.channels = channels;
    const Image reference = CpuRenderer().render(r);
    const Image image = render(r);
    const test::ImageDiff d = test::compareImages(image, reference);
    EXPECT_TRUE(test::withinRenderTolerance(d))
        << modeName(mode) << ": mean " << d.mean << ", p99 " << d.p99 << " in "
        << test::writeFailureImages(std::string("regions-") + modeName(mode), image, reference);
  }
}

TEST(MaskedVolumes, RefusesMasksOfAnotherShapeOrType) {
  const Volume data = Volume::zeros(VoxelType::UInt16, {4, 4, 4});
  Volume out;
  EXPECT_THROW(maskVolume(data, Volume::zeros(VoxelType::UInt8, {4, 4, 3}), out), Error);
  EXPECT_THROW(maskVolume(data, Volume::zeros(VoxelType::UInt16, {4, 4, 4}), out), Error);
}

TEST(MaskedVolumes, OneCopyPerChannelAndMaskRewrittenInPlace) {
  Volume data = Volume::allocate(VoxelType::UInt8, {4, 4, 4});
  for (auto& v : data.voxels<std::uint8_t>())
    v = 7;
  Volume keep = Volume::zeros(VoxelType::UInt8, {4, 4, 4});
  keep.voxels<std::uint8_t>()[5] = 1;
  FrameRequest r;
  r.channels.push_back({&data, {}, &keep, -1});
  MaskedVolumes masked;
  const FrameRequest a = masked.substitute(r);
  ASSERT_EQ(a.channels[0].keep, nullptr);
  const Volume* copy = a.channels[0].volume;
  EXPECT_EQ(copy->voxels<std::uint8_t>()[5], 7);
  EXPECT_EQ(copy->voxels<std::uint8_t>()[6], 0);
  const std::uint64_t version = copy->version();
  keep.voxels<std::uint8_t>()[6] = 1;
  keep.markModified();
  const FrameRequest b = masked.substitute(r);
  EXPECT_EQ(b.channels[0].volume, copy);  // the same copy, rewritten
  EXPECT_GT(copy->version(), version);
  EXPECT_EQ(copy->voxels<std::uint8_t>()[6], 7);
  EXPECT_EQ(masked.size(), 1u);
  EXPECT_EQ(data.voxels<std::uint8_t>()[0], 7);  // the data stay
}

INSTANTIATE_TEST_SUITE_P(Renderers, RegionLooks,
                         ::testing::Values(Engine::Gl, Engine::CpuRayCaster), test::engineTestName);
INSTANTIATE_TEST_SUITE_P(Renderers, Culling,
                         ::testing::Values(Engine::Reference, Engine::Gl, Engine::CpuRayCaster),
                         test::engineTestName);

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

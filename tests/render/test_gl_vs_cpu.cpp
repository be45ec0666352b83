// The GL ray caster against the CPU reference, on a small sample, for every
// mode, MIP, shading, depth cueing and each transfer-function parameter. The
// tolerance is that of test::withinRenderTolerance (docs/rendering.md); a
// failure writes both images and their difference.
#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "core/Error.h"
#include "process/SampleGenerator.h"
#include "render/CpuRenderer.h"
#include "render/ImageCompare.h"
#include "render/RenderTestSupport.h"
#include "render/cpu/CpuRayCaster.h"
#include "render/gl/VolumeBricks.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

const Dataset& sample() {
  return test::smallSample();
}

FrameRequest baseRequest() {
  return test::smallSampleRequest(64, 56, {25, -35, 10});
}

struct Variant {
  const char* name;
  std::function<void(FrameRequest&)> change;
};

void PrintTo(const Variant& v, std::ostream* os) {
  *os << v.name;
}

class GlMatchesCpu : public ::testing::TestWithParam<Variant> {};
class CpuRayCasterMatchesCpu : public ::testing::TestWithParam<Variant> {};

CpuRayCaster& cpuRayCaster() {
  static CpuRayCaster caster;
  return caster;
}

// The CPU ray caster computes what the reference does, in another order and
// with fast pow: it must be far closer than the tolerance allows GL.
TEST_P(CpuRayCasterMatchesCpu, AlmostExactly) {
  FrameRequest r = baseRequest();
  GetParam().change(r);
  const Image reference = CpuRenderer().render(r);
  const Image fast = cpuRayCaster().render(r);
  const test::ImageDiff d = test::compareImages(reference, fast);
  EXPECT_LE(d.max, 2) << "mean " << d.mean << "; images in "
                      << (d.max <= 2 ? ""
                                     : test::writeFailureImages(
                                           std::string("raycaster-vs-cpu-") + GetParam().name,
                                           reference, fast));
  EXPECT_LT(d.mean, 0.05);
}

TEST_P(GlMatchesCpu, WithinTolerance) {
  FrameRequest r = baseRequest();
  GetParam().change(r);
  const Image cpu = CpuRenderer().render(r);
  const Image gl = test::glRenderer().render(r);
  const test::ImageDiff d = test::compareImages(cpu, gl);
  const bool ok = test::withinRenderTolerance(d);
  EXPECT_TRUE(ok) << "mean " << d.mean << ", p99 " << d.p99 << ", max " << d.max << "; images in "
                  << (ok ? ""
                         : test::writeFailureImages(std::string("gl-vs-cpu-") + GetParam().name,
                                                    cpu, gl));

  // The variant must change the picture, or it tests nothing.
  if (std::string(GetParam().name) != "base") {
    const Image base = CpuRenderer().render(baseRequest());
    const test::ImageDiff change = test::compareImages(base, cpu);
    EXPECT_TRUE(change.mean > 0.05 && change.max > 8)
        << GetParam().name << " has no effect: mean " << change.mean << ", max " << change.max;
  }
  // And the picture must not be empty.
  int brightest = 0;
  for (std::size_t i = 0; i < cpu.rgba.size(); ++i) {
    if (i % 4 != 3)
      brightest = std::max(brightest, int(cpu.rgba[i]));
  }
  EXPECT_GT(brightest, 40);
}

// Channels 3 and 4 repeat the sample's data with other looks: five
// channels take two textures of four components.
void addTwoChannels(FrameRequest& r) {
  for (std::size_t c : {1, 2}) {
    RenderChannel extra = r.channels[c];
    extra.settings.color = c == 1 ? glm::vec3(1, 1, 0) : glm::vec3(1, 0.3f, 0.3f);
    extra.settings.low = 0.2f;
    extra.settings.alpha = 0.3f;
    r.channels.push_back(extra);
  }
}

// Channel 1 as 16 bits (value × 257) with its display range scaled to
// match: the picture must not change, though the texture now holds floats.
const Volume& channelAs16Bit() {
  static const Volume wide = [] {
    const Volume& narrow = sample().volume(1);
    Volume v = Volume::allocate(VoxelType::UInt16, narrow.extent());
    v.setSpacing(narrow.spacing());
    const auto in = narrow.voxels<std::uint8_t>();
    auto out = v.voxels<std::uint16_t>();
    for (std::size_t i = 0; i < in.size(); ++i)
      out[i] = static_cast<std::uint16_t>(in[i] * 257);
    return v;
  }();
  return wide;
}

auto allChannels(std::function<void(ChannelSettings&)> f) {
  return [f](FrameRequest& r) {
    for (auto& c : r.channels)
      f(c.settings);
  };
}

const std::vector<Variant>& variants() {
  static const std::vector<Variant> all = {
      Variant{"base", [](FrameRequest&) {}},
      Variant{"layered", [](FrameRequest& r) { r.view.mode = RenderMode::Layered; }},
      Variant{"layered_order",
              [](FrameRequest& r) {
                r.view.mode = RenderMode::Layered;
                r.view.layerOrder = {2, 0, 1};
              }},
      Variant{"composite", [](FrameRequest& r) { r.view.mode = RenderMode::Composite; }},
      Variant{"mip", allChannels([](ChannelSettings& s) { s.mip = true; })},
      Variant{"mip_one_channel", [](FrameRequest& r) { r.channels[1].settings.mip = true; }},
      Variant{"no_shading", allChannels([](ChannelSettings& s) { s.shading = false; })},
      Variant{"specular", allChannels([](ChannelSettings& s) {
                s.specular = 1.0f;
                s.shininess = 2.0f;
                s.diffuse = 0.2f;
              })},
      Variant{"ambient_diffuse", allChannels([](ChannelSettings& s) {
                s.ambient = 0.1f;
                s.diffuse = 1.0f;
              })},
      Variant{"depth_cue",
              [](FrameRequest& r) {
                r.view.depthCue = true;
                r.view.depthCueScale = 0.9f;
                r.view.background = {0.2f, 0.2f, 0.3f};
              }},
      Variant{"background",
              [](FrameRequest& r) {
                r.view.background = {0.5f, 0.4f, 0.1f};
              }},
      Variant{"gamma", allChannels([](ChannelSettings& s) { s.gamma = 3.0f; })},
      Variant{"offset", allChannels([](ChannelSettings& s) { s.offset = 0.35f; })},
      Variant{"low", allChannels([](ChannelSettings& s) { s.low = 0.3f; })},
      Variant{"high", allChannels([](ChannelSettings& s) { s.high = 0.5f; })},
      Variant{"boundary", allChannels([](ChannelSettings& s) { s.boundary = 0.3f; })},
      Variant{"alpha", allChannels([](ChannelSettings& s) { s.alpha = 0.15f; })},
      Variant{"luminance", allChannels([](ChannelSettings& s) { s.luminance = 2.5f; })},
      Variant{"color",
              [](FrameRequest& r) {
                r.channels[0].settings.color = {1, 0.5f, 0};
              }},
      Variant{"sample_rate", allChannels([](ChannelSettings& s) { s.sampleRate = 0.4f; })},
      Variant{"layered_own_sample_rates",
              [](FrameRequest& r) {
                r.view.mode = RenderMode::Layered;
                r.channels[0].settings.sampleRate = 0.4f;
                r.channels[2].settings.sampleRate = 2.0f;
              }},
      Variant{"mixed_voxel_types",
              [](FrameRequest& r) {
                r.channels[1].volume = &channelAs16Bit();
                r.channels[1].settings.rangeMax *= 257.0f;
                r.channels[1].settings.low = 0.3f;
              }},
      Variant{"five_channels_layered",
              [](FrameRequest& r) {
                addTwoChannels(r);
                r.view.mode = RenderMode::Layered;
                r.view.layerOrder = {4, 0, 3, 1, 2};
              }},
      Variant{"five_channels_composite",
              [](FrameRequest& r) {
                addTwoChannels(r);
                r.view.mode = RenderMode::Composite;
                r.channels[3].settings.mip = true;
              }},
      Variant{"invisible", [](FrameRequest& r) { r.channels[0].settings.visible = false; }},
      Variant{"range", allChannels([](ChannelSettings& s) { s.rangeMax = 80.0f; })},
      Variant{"ortho",
              [](FrameRequest& r) { r.view.camera.projection = Projection::Orthographic; }},
      Variant{"zoom_pan",
              [](FrameRequest& r) {
                r.view.camera.zoom = 2.0f;
                r.view.camera.panX = 0.1f;
                r.view.camera.panY = -0.05f;
              }},
      Variant{"view_from_x",
              [](FrameRequest& r) {
                r.view.camera.rotation = {0, -90, 0};
              }},
      Variant{"anisotropic",
              [](FrameRequest& r) {
                // Spacing lives on the volumes; use a copy with z stretched.
                static std::vector<Volume> stretched = [] {
                  std::vector<Volume> v;
                  for (std::size_t c = 0; c < sample().channelCount(); ++c) {
                    v.push_back(sample().volume(c).clone());
                    v.back().setSpacing({0.5, 0.5, 3.0});
                  }
                  return v;
                }();
                for (std::size_t c = 0; c < r.channels.size(); ++c)
                  r.channels[c].volume = &stretched[c];
              }},
      Variant{"window", allChannels([](ChannelSettings& s) {
                s.low = 0.2f;
                s.offset = 0.4f;
                s.high = 0.6f;
              })},
      Variant{"all_16_bit",
              [](FrameRequest& r) {
                // Every channel 16 bits (one texture or copy of that type).
                static std::vector<Volume> wide = [] {
                  std::vector<Volume> v;
                  for (std::size_t c = 0; c < sample().channelCount(); ++c) {
                    const Volume& narrow = sample().volume(c);
                    v.push_back(Volume::allocate(VoxelType::UInt16, narrow.extent()));
                    v.back().setSpacing(narrow.spacing());
                    const auto in = narrow.voxels<std::uint8_t>();
                    auto out = v.back().voxels<std::uint16_t>();
                    for (std::size_t i = 0; i < in.size(); ++i)
                      out[i] = static_cast<std::uint16_t>(in[i] * 200);
                  }
                  return v;
                }();
                for (std::size_t c = 0; c < r.channels.size(); ++c) {
                  r.channels[c].volume = &wide[c];
                  r.channels[c].settings.rangeMax = 30000.0f;  // brighter
                }
              }},
  };
  return all;
}

auto variantName = [](const auto& param) { return std::string(param.param.name); };
INSTANTIATE_TEST_SUITE_P(Settings, GlMatchesCpu, ::testing::ValuesIn(variants()), variantName);
INSTANTIATE_TEST_SUITE_P(Settings, CpuRayCasterMatchesCpu, ::testing::ValuesIn(variants()),
                         variantName);

TEST(GlRenderer, BricksGiveTheSamePictureAsOneTexture) {
  test::glContext();
  FrameRequest r = baseRequest();
  const Image whole = test::glRenderer().render(r);
  GlRendererOptions options;
  options.maxBrickEdge = 20;  // 48×44×20 → several bricks per axis
  GlRenderer bricked(options);
  const Image parts = bricked.render(r);
  const test::ImageDiff d = test::compareImages(whole, parts);
  EXPECT_LE(d.max, 2) << "mean " << d.mean;
  // Streaming bricks through a budget smaller than the data: same picture.
  options.gpuBudgetBytes = 1000;
  GlRenderer streamed(options);
  EXPECT_LE(test::compareImages(whole, streamed.render(r)).max, 2);
}

// The budget holds the textures of the volumes drawn last: drawing others
// lets those drawn longest ago go, and a picture whose textures exceed the
// budget keeps none. The pictures stay the same.
TEST(GlRenderer, TexturesPastTheGpuBudgetGoLeastRecentlyDrawnFirst) {
  test::glContext();
  const FrameRequest a = baseRequest();
  std::vector<Volume> copies;
  std::vector<const Volume*> volumes;
  for (const RenderChannel& c : a.channels) {
    copies.push_back(c.volume->clone());
    volumes.push_back(c.volume);
  }
  FrameRequest b = a;  // the same voxels, other volumes
  for (std::size_t c = 0; c < b.channels.size(); ++c)
    b.channels[c].volume = &copies[c];
  const std::size_t each = VolumeBricks::textureBytes(volumes);
  GlRendererOptions options;
  options.gpuBudgetBytes = each * 3 / 2;
  GlRenderer budgeted(options);
  const Image first = budgeted.render(a);
  EXPECT_EQ(budgeted.residentBytes(), each);
  EXPECT_LE(test::compareImages(first, budgeted.render(b)).max, 0);
  EXPECT_EQ(budgeted.residentBytes(), each);  // a's went to make room
  EXPECT_LE(test::compareImages(first, budgeted.render(a)).max, 0);
  EXPECT_EQ(budgeted.residentBytes(), each);
  GlRenderer roomy;  // 3 GiB: both stay
  roomy.render(a);
  roomy.render(b);
  EXPECT_EQ(roomy.residentBytes(), 2 * each);
  budgeted.setGpuBudget(each / 2);  // less than one picture's: bricks drawn one by one
  EXPECT_LE(test::compareImages(first, budgeted.render(a)).max, 2);
  EXPECT_EQ(budgeted.residentBytes(), 0u);
}

TEST(GlRenderer, EmptySpaceSkippingDoesNotChangeThePicture) {
  test::glContext();  // a renderer needs a current context
  for (RenderMode mode : {RenderMode::DepthSorted, RenderMode::Layered}) {
    FrameRequest r = baseRequest();
    r.view.mode = mode;
    for (auto& c : r.channels)
      c.settings.low = 0.3f;
    GlRendererOptions options;
    options.emptySpaceSkipping = false;
    GlRenderer plain(options);
    const test::ImageDiff d = test::compareImages(test::glRenderer().render(r), plain.render(r));
    EXPECT_LE(d.max, 1) << "mean " << d.mean;
  }
}

// Also along the axes, where rays run parallel to block faces (and may lie
// on them) and the block walk must neither stall nor skip.
TEST(CpuRayCaster, EmptySpaceSkippingDoesNotChangeThePicture) {
  struct Case {
    RenderMode mode;
    glm::vec3 rotation;
    Projection projection;
  };
  for (const Case& c : {Case{RenderMode::DepthSorted, {25, -35, 10}, Projection::Perspective},
                        Case{RenderMode::Layered, {25, -35, 10}, Projection::Perspective},
                        Case{RenderMode::Composite, {25, -35, 10}, Projection::Perspective},
                        Case{RenderMode::DepthSorted, {0, 0, 0}, Projection::Orthographic},
                        Case{RenderMode::DepthSorted, {0, -90, 0}, Projection::Orthographic},
                        Case{RenderMode::Layered, {90, 0, 0}, Projection::Perspective}}) {
    const RenderMode mode = c.mode;
    FrameRequest r = baseRequest();
    r.view.mode = mode;
    r.view.camera.rotation = c.rotation;
    r.view.camera.projection = c.projection;
    r.jitter = c.projection == Projection::Perspective;
    for (auto& channel : r.channels)
      channel.settings.low = 0.3f;
    r.channels[2].settings.mip = true;
    CpuRayCasterOptions options;
    options.emptySpaceSkipping = false;
    CpuRayCaster plain(options);
    const Image unskipped = plain.render(r);
    const test::ImageDiff d = test::compareImages(cpuRayCaster().render(r), unskipped);
    EXPECT_EQ(d.max, 0) << "mode " << static_cast<int>(mode) << " from " << c.rotation.x << ","
                        << c.rotation.y << ", mean " << d.mean;
    // And the picture is not empty, or the comparison says nothing.
    int brightest = 0;
    for (std::size_t i = 0; i < unskipped.rgba.size(); ++i) {
      if (i % 4 != 3)
        brightest = std::max(brightest, int(unskipped.rgba[i]));
    }
    EXPECT_GT(brightest, 40);
  }
}

// Previews (half the sample rate or less, as while dragging) read the volumes at
// half resolution: a different picture from the full-resolution data's at
// that rate, but close to it and to the picture at full quality. Averaging
// dims the thinnest fibres of this small sample below the threshold, so a
// preview covers up to a third less of it.
TEST(CpuRayCaster, PreviewsReadTheHalfResolutionCopy) {
  for (const RenderMode mode : {RenderMode::DepthSorted, RenderMode::Layered}) {
    FrameRequest r = baseRequest();
    r.view.mode = mode;
    r.sampleRateScale = 0.5f;
    CpuRayCasterOptions options;
    options.halfResolutionPreviews = false;
    CpuRayCaster fullResolution(options);
    const Image half = cpuRayCaster().render(r);
    const Image full = fullResolution.render(r);
    const test::ImageDiff d = test::compareImages(half, full);
    EXPECT_GT(d.max, 0) << "the half-resolution copy is not read";
    EXPECT_LE(d.mean, 2.0);
    EXPECT_LE(d.p99, 40.0);
    r.sampleRateScale = 1.0f;
    const Image best = fullResolution.render(r);
    EXPECT_LE(test::compareImages(half, best).mean, 2.5);
    EXPECT_NEAR(test::coverage(half), test::coverage(best), test::coverage(best) / 3.0);
    EXPECT_GT(test::coverage(half), 0.05);
    // A quarter of the rate, as the viewer asks at small scales: steps of
    // two half-resolution voxels, still close to the picture at rest.
    r.sampleRateScale = 0.25f;
    const Image quarterRate = cpuRayCaster().render(r);
    EXPECT_GT(test::compareImages(quarterRate, half).max, 0);
    EXPECT_LE(test::compareImages(quarterRate, best).mean, 3.5);
    EXPECT_NEAR(test::coverage(quarterRate), test::coverage(best), test::coverage(best) / 3.0);
  }
}

// The copy of the data follows the volumes: changed voxels, a changed
// threshold and another volume in the same place all show at once.
TEST(CpuRayCaster, FollowsChangesOfDataAndSettings) {
  static Volume copy = sample().volume(0).clone();
  FrameRequest r = baseRequest();
  r.channels[0].volume = &copy;
  CpuRayCaster caster;
  const Image before = caster.render(r);
  auto voxels = copy.voxels<std::uint8_t>();
  std::fill(voxels.begin(), voxels.end(), std::uint8_t{0});
  copy.markModified();
  const Image cleared = caster.render(r);
  EXPECT_EQ(test::compareImages(cleared, CpuRenderer().render(r)).max, 0);
  EXPECT_GT(test::compareImages(before, cleared).max, 8);
  r.channels[1].settings.low = 0.5f;
  EXPECT_LE(test::compareImages(caster.render(r), CpuRenderer().render(r)).max, 2);
}

TEST(GlRenderer, JitterVariesWithTheFrameButStaysClose) {
  FrameRequest r = baseRequest();
  const Image a = test::glRenderer().render(r);
  r.frameIndex = 7;
  const Image b = test::glRenderer().render(r);
  const test::ImageDiff d = test::compareImages(a, b);
  EXPECT_GT(d.max, 0);
  EXPECT_LT(d.mean, 3.0);
}

// A region of the frame holds exactly the pixels the whole frame has there,
// for both renderers and every mode, so tiles drawn one by one join
// seamlessly.
Image crop(const Image& image, const FrameRequest::Region& r) {
  Image out;
  out.width = r.width;
  out.height = r.height;
  for (std::size_t y = 0; y < r.height; ++y) {
    const auto row =
        image.rgba.begin() + static_cast<std::ptrdiff_t>(((r.y + y) * image.width + r.x) * 4);
    out.rgba.insert(out.rgba.end(), row, row + static_cast<std::ptrdiff_t>(r.width * 4));
  }
  return out;
}

TEST(Renderers, ARegionHasThePixelsOfTheWholeFrame) {
  test::glContext();
  for (RenderMode mode : {RenderMode::DepthSorted, RenderMode::Layered, RenderMode::Composite}) {
    FrameRequest r = baseRequest();
    r.view.mode = mode;
    r.channels[1].settings.mip = true;
    const Image glWhole = test::glRenderer().render(r);
    const Image cpuWhole = CpuRenderer().render(r);
    const Image casterWhole = cpuRayCaster().render(r);
    for (const FrameRequest::Region region :
         {FrameRequest::Region{0, 0, 64, 56}, FrameRequest::Region{13, 7, 21, 30},
          FrameRequest::Region{40, 50, 24, 6}}) {
      r.region = region;
      const Image gl = test::glRenderer().render(r);
      ASSERT_EQ(gl.width, region.width);
      ASSERT_EQ(gl.height, region.height);
      EXPECT_EQ(gl.rgba, crop(glWhole, region).rgba)
          << static_cast<int>(mode) << " at " << region.x;
      EXPECT_EQ(CpuRenderer().render(r).rgba, crop(cpuWhole, region).rgba);
      EXPECT_EQ(cpuRayCaster().render(r).rgba, crop(casterWhole, region).rgba);
    }
  }
}

TEST(Renderers, ARegionOutsideTheFrameIsRefused) {
  FrameRequest r = baseRequest();
  r.region = {60, 0, 8, 8};  // 60 + 8 > 64
  EXPECT_THROW(CpuRenderer().render(r), Error);
  EXPECT_THROW(cpuRayCaster().render(r), Error);
  r.region = {0, 0, 0, 8};
  EXPECT_THROW(CpuRenderer().render(r), Error);
  EXPECT_THROW(cpuRayCaster().render(r), Error);
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

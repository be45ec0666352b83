// The detail a view needs of a pyramid (scene/ViewDetail.h): the part it
// sees, the level for its pixels, and that part read brick by brick into a
// box of the level that the scene places where the whole has it; a zoomed
// view of the box equals the same view of the whole level.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <thread>

#include <glm/geometric.hpp>

#include "core/Error.h"
#include "io/ReaderRegistry.h"
#include "process/SampleGenerator.h"
#include "render/CpuRenderer.h"
#include "render/ImageCompare.h"
#include "scene/BrickCache.h"
#include "scene/BrickView.h"
#include "scene/ProjectScene.h"
#include "scene/Pyramid.h"
#include "scene/ViewDetail.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

namespace fs = std::filesystem;

// A 2-channel sample of 128 × 96 × 24 in bricks of 16 × 16 × 8, 3 levels
// (every level halves x and y; z stays at 24, being coarser already).
fs::path pyramid(const std::string& name) {
  const fs::path out = test::scratchDir("detail-" + name) / "sample.ome.zarr";
  SampleOptions s;
  s.size = {128, 96, 24};
  s.channels = 2;
  s.seed = 5;
  PyramidOptions o;
  o.chunks = {8, 16, 16};
  o.levels = 3;
  writePyramid(slabsOf(generateSample(s)), out, o);
  return out;
}

ProjectScene sceneAt(const fs::path& store, std::size_t level) {
  ProjectScene scene;
  DataSource source;
  source.paths = {store.string()};
  source.level = level;
  addDataset(scene, source);
  return scene;
}

TEST(ViewDetail, AViewZoomedInSeesItsMiddleAndFinerPixels) {
  const fs::path store = pyramid("visible");
  ProjectScene scene = sceneAt(store, 0);
  scene.project.views[0].settings.camera = CameraSettings{};
  const std::optional<VisiblePart> all = visiblePart(scene, 0, 0, 200, 200);
  ASSERT_TRUE(all);
  EXPECT_EQ(all->box, (VoxelBox{0, 0, 0, 128, 96, 24}));
  scene.project.views[0].settings.camera.zoom = 4.0f;
  scene.project.views[0].settings.camera.projection = Projection::Orthographic;
  const std::optional<VisiblePart> middle = visiblePart(scene, 0, 0, 200, 200);
  ASSERT_TRUE(middle);
  // Orthographic: a quarter of the bounding sphere's diameter (it fits the
  // frame at zoom 1) about the middle, all of z, a pixel's margin and a
  // voxel's rounding either way.
  const glm::dvec3 spacing = scene.datasets[0].data->spacing();
  const double across = glm::length(glm::dvec3(128, 96, 24) * spacing) / 4.0 / spacing.x;
  const VoxelBox b = middle->box;
  EXPECT_NEAR(0.5 * static_cast<double>(b.x0 + b.x1), 64.0, 1.5);
  EXPECT_NEAR(0.5 * static_cast<double>(b.y0 + b.y1), 48.0, 1.5);
  EXPECT_NEAR(static_cast<double>(b.x1 - b.x0), across + 2.0, 2.5);
  EXPECT_NEAR(static_cast<double>(b.y1 - b.y0), across + 2.0, 2.5);
  EXPECT_EQ(b.z0, 0u);
  EXPECT_EQ(b.z1, 24u);
  EXPECT_NEAR(middle->footprint, all->footprint / 4.0, all->footprint * 0.05);
  // Panned off the data: nothing is seen.
  scene.project.views[0].settings.camera.panX = 3.0f;
  EXPECT_FALSE(visiblePart(scene, 0, 0, 200, 200));
}

TEST(ViewDetail, ThePlanTakesTheLevelForThePixelsWithinTheBound) {
  const fs::path store = pyramid("plan");
  const auto source = openBrickSource(store);
  ASSERT_TRUE(source);
  ASSERT_EQ(source->levels().size(), 3u);
  const glm::dvec3 s0 = source->levels()[0].spacing;
  // The middle quarter of level 2 (32 × 24 × 24), seen at level-0 pixels.
  const VisiblePart middle{{12, 9, 0, 20, 15, source->levels()[2].extent.z}, s0.x};
  const DetailPlan fine = planDetail(*source, 2, {middle}, 256 << 10);
  EXPECT_EQ(fine.level, 0u);
  EXPECT_FALSE(fine.whole);
  EXPECT_LE(fine.box.x0, 48u);
  EXPECT_GE(fine.box.x1, 80u);
  EXPECT_EQ(fine.box.z1, 24u);
  // No bound: all of level 0 is read whole.
  EXPECT_TRUE(planDetail(*source, 2, {middle}, 0).whole);
  // Pixels of two level-0 voxels: level 1.
  EXPECT_EQ(planDetail(*source, 2, {{middle.box, 2.0 * s0.x}}, 256 << 10).level, 1u);
  // A bound too small for the middle of level 0: a coarser level.
  EXPECT_GE(planDetail(*source, 2, {middle}, 32 << 10).level, 1u);
  // What covers what.
  EXPECT_TRUE(covers(fine, fine, *source));
  EXPECT_TRUE(covers({0, wholeLevel(*source, 0), true}, fine, *source));
  EXPECT_FALSE(covers({1, wholeLevel(*source, 1), true}, fine, *source));
  DetailPlan moved = fine;
  moved.box.x0 = 0;
  EXPECT_FALSE(covers(fine, moved, *source));
}

TEST(ViewDetail, AZoomedViewOfABoxOfLevelZeroEqualsTheViewOfAllOfIt) {
  const fs::path store = pyramid("render");
  ProjectScene whole = sceneAt(store, 0);
  ProjectScene boxed = sceneAt(store, 2);  // opened coarse, as the viewer does
  CameraSettings camera;
  camera.zoom = 6.0f;
  camera.rotation = {6.0f, -8.0f, 3.0f};
  camera.panX = 0.05f;
  for (ProjectScene* s : {&whole, &boxed}) {
    s->project.views[0].settings.camera = camera;
    s->project.views[0].settings.boundingBox = true;
    s->project.datasets[0].channels = whole.project.datasets[0].channels;  // one look
  }
  const auto source = openBrickSource(store);
  ASSERT_TRUE(source);
  const std::optional<VisiblePart> seen = visiblePart(boxed, 0, 0, 96, 96);
  ASSERT_TRUE(seen);
  // A bound just below all of level 0 (its 144 bricks of 4 KiB).
  const DetailPlan plan = planDetail(*source, 2, {*seen}, (144 << 12) - 1);
  ASSERT_EQ(plan.level, 0u);
  ASSERT_FALSE(plan.whole);
  BrickCache cache(source, 1 << 20);
  boxed.datasets[0].data = readDetail(cache, plan, DetailLike(*boxed.datasets[0].data), 0);
  const Dataset& box = *boxed.datasets[0].data;
  ASSERT_TRUE(box.levelBox().has_value());
  EXPECT_EQ(box.levelBox()->whole, (Extent{128, 96, 24}));
  EXPECT_LT(box.extent().voxelCount(), (Extent{128, 96, 24}.voxelCount() / 2))
      << box.extent().x << " × " << box.extent().y << " × " << box.extent().z;
  EXPECT_FALSE(box.finestSpacing().has_value());
  EXPECT_EQ(box.spacing(), whole.datasets[0].data->spacing());
  // The whole is framed: the centre stays, the scene's data box is all of it.
  EXPECT_EQ(viewDataCentre(boxed, 0), viewDataCentre(whole, 0));
  CpuRenderer reference;
  const Image a = reference.render(viewRequest(whole, 0, 96, 96));
  const Image b = reference.render(viewRequest(boxed, 0, 96, 96));
  const test::ImageDiff d = test::compareImages(a, b);
  EXPECT_TRUE(test::withinRenderTolerance(d))
      << "mean " << d.mean << ", p99 " << d.p99 << ", max " << d.max << " in "
      << test::writeFailureImages("view_detail_box", a, b);
  EXPECT_GT(test::coverage(b), 0.2);
  // The coarse level it was opened at differs: the test can tell.
  const Image coarse = reference.render(viewRequest(sceneAt(store, 2), 0, 96, 96));
  EXPECT_FALSE(test::withinRenderTolerance(test::compareImages(a, coarse)));
}

TEST(ViewDetail, ABoxWhoseBricksDoNotFitTheCacheIsAnErrorNamingTheStore) {
  const fs::path store = pyramid("budget");
  const auto source = openBrickSource(store);
  ASSERT_TRUE(source);
  ProjectScene scene = sceneAt(store, 2);
  const DetailPlan plan{0, {0, 0, 0, 128, 96, 24}, true};
  BrickCache cache(source, 64 << 10);
  try {
    readDetail(cache, plan, DetailLike(*scene.datasets[0].data), 0);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::TooLarge);
    EXPECT_NE(std::string(e.what()).find("sample.ome.zarr"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("budget"), std::string::npos) << e.what();
  }
}

// While a part is read, it is offered as it stands: at once where the
// coarsest level is in, each finer brick not read yet stood in for by the
// coarsest (its voxels repeated), of the final part's extent and place.
// A pyramid whose level-0 bricks take 50 ms each to read, as from a slow disk.
class SlowFinest final : public BrickSource {
 public:
  explicit SlowFinest(std::shared_ptr<const BrickSource> inner) : inner_(std::move(inner)) {}
  const std::vector<BrickLevel>& levels() const override { return inner_->levels(); }
  std::size_t channels() const override { return inner_->channels(); }
  std::size_t frames() const override { return inner_->frames(); }
  VoxelType type() const override { return inner_->type(); }
  const std::string& unit() const override { return inner_->unit(); }
  const std::string& source() const override { return inner_->source(); }
  std::vector<std::byte> readBrick(const BrickKey& key) const override {
    if (key.level == 0)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    return inner_->readBrick(key);
  }

 private:
  std::shared_ptr<const BrickSource> inner_;
};

TEST(ViewDetail, APartIsOfferedAtOnceWithCoarserBricksStandingIn) {
  const fs::path store = pyramid("partial");
  const auto source = std::make_shared<SlowFinest>(openBrickSource(store));
  ProjectScene scene = sceneAt(store, 2);
  const DetailLike like(*scene.datasets[0].data);
  BrickCache cache(source, 4 << 20);
  const DetailPlan coarsest{2, wholeLevel(*source, 2), true};
  const Dataset level2 = readDetail(cache, coarsest, like, 0);
  const DetailPlan part{0, {32, 16, 0, 96, 80, 24}, false};
  std::vector<Dataset> offered;
  const Dataset final =
      readDetail(cache, part, like, 0, {}, [&](Dataset d) { offered.push_back(std::move(d)); });
  ASSERT_FALSE(offered.empty());
  const Dataset& first = offered.front();
  EXPECT_EQ(first.extent(), final.extent());
  EXPECT_EQ(first.levelBox(), final.levelBox());
  EXPECT_EQ(first.spacing(), final.spacing());
  const Extent e = final.extent();
  const auto whole2 = source->levels()[2].extent, whole0 = source->levels()[0].extent;
  bool differs = false;
  for (std::size_t c = 0; c < 2; ++c) {
    const Volume &stand = first.volume(c), &fine = final.volume(c), &coarse = level2.volume(c);
    for (std::size_t z = 0; z < e.z; z += 5)
      for (std::size_t y = 0; y < e.y; y += 7)
        for (std::size_t x = 0; x < e.x; x += 3) {
          const std::size_t cx = (x + 32) * whole2.x / whole0.x,
                            cy = (y + 16) * whole2.y / whole0.y, cz = z * whole2.z / whole0.z;
          // The coarse voxel, or the fine one where its brick came first.
          const std::uint8_t v = stand.voxels<std::uint8_t>()[stand.index(x, y, z)],
                             f = fine.voxels<std::uint8_t>()[fine.index(x, y, z)];
          ASSERT_TRUE(v == coarse.voxels<std::uint8_t>()[coarse.index(cx, cy, cz)] || v == f)
              << x << "," << y << "," << z;
          differs = differs || v != f;
        }
  }
  EXPECT_TRUE(differs);
}

// A time series of a pyramid streams at the level its picture needs: one
// time point at a time, each the level's voxels of that time point.
TEST(ViewDetail, ATimeSeriesOfAPyramidStreamsAtTheLevelForThePicture) {
  const fs::path store = test::scratchDir("detail-series") / "series.ome.zarr";
  Dataset series({ChannelInfo{"a"}, ChannelInfo{"b"}}, 3);
  for (std::size_t t = 0; t < 3; ++t) {
    SampleOptions s;
    s.size = {128, 96, 24};
    s.channels = 2;
    s.seed = 10 + static_cast<std::uint32_t>(t);
    Dataset frame = generateSample(s);
    for (std::size_t c = 0; c < 2; ++c)
      series.setVolume(c, t, std::move(frame.volume(c)));
  }
  PyramidOptions o;
  o.chunks = {8, 16, 16};
  o.levels = 3;
  writePyramid(slabsOf(std::move(series)), store, o);
  DataSource source;
  source.paths = {store.string()};
  ReadOptions read;
  read.detailPixels = 60;  // level 1 (64 × 48) has a voxel per pixel, level 2 not
  Dataset streamed = openSource(source, read, 0);
  ASSERT_TRUE(streamed.isStreamed());
  EXPECT_EQ(streamed.frameCount(), 3u);
  EXPECT_EQ(streamed.extent(), (Extent{64, 48, 24}));
  streamed.showFrame(2);
  ASSERT_TRUE(streamed.isResident(2));
  ReadOptions whole;
  whole.level = 1;
  const Dataset level1 = openDataset(store, whole);
  ASSERT_EQ(level1.frameCount(), 3u);
  for (std::size_t c = 0; c < 2; ++c) {
    const Volume& a = streamed.volume(c, 2);
    const Volume& b = level1.volume(c, 2);
    ASSERT_EQ(a.extent(), b.extent());
    EXPECT_TRUE(std::equal(a.bytes().begin(), a.bytes().end(), b.bytes().begin())) << c;
  }
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

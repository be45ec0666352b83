// Pyramids read brick by brick (core/BrickSource.h, scene/BrickCache.h,
// scene/BrickView.h): bricks equal the level read whole; a view assembled
// from them at rest equals the level; coarser bricks stand in until finer
// ones arrive; the cache stays within a budget smaller than the data; a
// brick that cannot be read is an error naming it and a hole.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>

#include "core/Error.h"
#include "io/ReaderRegistry.h"
#include "process/SampleGenerator.h"
#include "scene/BrickCache.h"
#include "scene/BrickView.h"
#include "scene/ProjectScene.h"
#include "scene/Pyramid.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

namespace fs = std::filesystem;

// A 2-channel sample of 70 × 52 × 40 in bricks of 16 × 16 × 8, 3 levels.
fs::path smallPyramid(const std::string& name) {
  const fs::path out = test::scratchDir("bricks") / (name + ".ome.zarr");
  fs::remove_all(out);
  SampleOptions s;
  s.size = {70, 52, 40};
  s.channels = 2;
  s.seed = 3;
  s.spacing = {1.0, 1.0, 1.0};  // every level halves every axis
  PyramidOptions o;
  o.chunks = {8, 16, 16};
  o.levels = 3;
  writePyramid(slabsOf(generateSample(s)), out, o);
  return out;
}

Dataset levelOf(const fs::path& store, std::size_t level) {
  ReadOptions r;
  r.level = level;
  return openDataset(store, r);
}

// The voxels of `box` of `v`, as a volume.
Volume crop(const Volume& v, const VoxelBox& box) {
  Volume out = Volume::allocate(v.type(), box.extent());
  const std::size_t b = bytesPerVoxel(v.type());
  for (std::size_t z = box.z0; z < box.z1; ++z)
    for (std::size_t y = box.y0; y < box.y1; ++y)
      for (std::size_t x = box.x0; x < box.x1; ++x)
        std::memcpy(out.bytes().data() + out.index(x - box.x0, y - box.y0, z - box.z0) * b,
                    v.bytes().data() + v.index(x, y, z) * b, b);
  return out;
}

std::uint8_t at(const Volume& v, std::size_t x, std::size_t y, std::size_t z) {
  return v.voxels<std::uint8_t>()[v.index(x, y, z)];
}

bool sameVoxels(const Volume& a, const Volume& b) {
  return a.extent() == b.extent() && a.type() == b.type() &&
         std::equal(a.bytes().begin(), a.bytes().end(), b.bytes().begin());
}

TEST(Bricks, EachLevelIsCutIntoItsChunks) {
  const fs::path store = smallPyramid("levels");
  const auto source = openBrickSource(store);
  ASSERT_TRUE(source);
  ASSERT_EQ(source->levels().size(), 3u);
  EXPECT_EQ(source->channels(), 2u);
  EXPECT_EQ(source->frames(), 1u);
  EXPECT_EQ(source->levels()[0].extent, (Extent{70, 52, 40}));
  EXPECT_EQ(source->levels()[0].brick, (Extent{16, 16, 8}));
  EXPECT_EQ(source->levels()[0].bricks(), (Extent{5, 4, 5}));
  EXPECT_EQ(source->levels()[1].extent, (Extent{35, 26, 20}));
  // An edge brick is clipped, and reads as that part of the level.
  const Dataset whole = levelOf(store, 0);
  const BrickKey edge{0, 0, 1, 4, 3, 4};
  const VoxelBox box = source->brickBox(edge);
  EXPECT_EQ(box, (VoxelBox{64, 48, 32, 70, 52, 40}));
  const std::vector<std::byte> voxels = source->readBrick(edge);
  const Volume expected = crop(whole.volume(1), box);
  ASSERT_EQ(voxels.size(), expected.byteSize());
  EXPECT_TRUE(std::equal(voxels.begin(), voxels.end(), expected.bytes().begin()));
  // A TIFF is not a pyramid.
  const fs::path tif = test::scratchDir("bricks") / "plain.tif";
  ASSERT_EQ(test::runCommand(test::shellQuote(test::fluxelBinary().string()) +
                                 " sample --size 8,8,4 " + test::shellQuote(tif.string()),
                             nullptr),
            0);
  EXPECT_FALSE(openBrickSource(tif));
}

TEST(Bricks, AViewAtRestEqualsTheLevelReadWhole) {
  const fs::path store = smallPyramid("rest");
  const auto source = openBrickSource(store);
  BrickCache cache(source, std::size_t{64} << 20);
  for (std::size_t level = 0; level < 3; ++level) {
    const Dataset whole = levelOf(store, level);
    const VoxelBox box = level == 0 ? VoxelBox{10, 5, 3, 61, 50, 33} : wholeLevel(*source, level);
    const BrickRequest request{level, 0, box};
    cache.want(wantedFor(*source, request));
    ASSERT_TRUE(cache.waitForWanted());
    const AssembledView view = assemble(cache, request);
    EXPECT_TRUE(view.complete()) << view.coarse << " " << view.missing << " " << view.failed;
    ASSERT_EQ(view.channels.size(), 2u);
    for (std::size_t c = 0; c < 2; ++c) {
      EXPECT_TRUE(sameVoxels(view.channels[c], crop(whole.volume(c), box)))
          << "level " << level << " channel " << c;
      EXPECT_EQ(view.channels[c].spacing(), whole.volume(c).spacing());
    }
  }
}

TEST(Bricks, CoarserBricksStandInUntilFinerOnesArrive) {
  const fs::path store = smallPyramid("coarse");
  const auto source = openBrickSource(store);
  BrickCache cache(source, std::size_t{64} << 20);
  // Only the coarsest level is read.
  cache.want(bricksFor(*source, {2, 0, wholeLevel(*source, 2)}));
  ASSERT_TRUE(cache.waitForWanted());
  const BrickRequest request{0, 0, wholeLevel(*source, 0)};
  const AssembledView view = assemble(cache, request);
  EXPECT_EQ(view.fine, 0u);
  EXPECT_EQ(view.coarse, 2u * 5 * 4 * 5);
  EXPECT_FALSE(view.complete());
  // Each level-0 voxel shows the level-2 voxel that covers it (4 × 4 × 4).
  const Dataset coarsest = levelOf(store, 2);
  for (std::size_t c = 0; c < 2; ++c) {
    const Volume& v = view.channels[c];
    const Volume& k = coarsest.volume(c);
    std::size_t wrong = 0;
    for (std::size_t z = 0; z < 40; ++z)
      for (std::size_t y = 0; y < 52; ++y)
        for (std::size_t x = 0; x < 70; ++x)
          wrong += at(v, x, y, z) != at(k, std::min<std::size_t>(x / 4, k.extent().x - 1),
                                        std::min<std::size_t>(y / 4, k.extent().y - 1),
                                        std::min<std::size_t>(z / 4, k.extent().z - 1));
    EXPECT_EQ(wrong, 0u) << "channel " << c;
  }
  // With the level's bricks read, the view refines in place to the level.
  cache.want(wantedFor(*source, request));
  ASSERT_TRUE(cache.waitForWanted());
  const AssembledView fine = assemble(cache, request);
  EXPECT_TRUE(fine.complete());
  EXPECT_TRUE(sameVoxels(fine.channels[0], levelOf(store, 0).volume(0)));
}

TEST(Bricks, TheCacheStaysWithinABudgetSmallerThanTheData) {
  const fs::path store = smallPyramid("budget");
  const auto source = openBrickSource(store);
  const std::size_t brick = 16 * 16 * 8;  // bytes of a whole 8-bit brick
  const std::size_t budget = 30 * brick;  // level 0 takes 200 bricks
  BrickCache cache(source, budget, 2);
  const BrickRequest request{0, 0, wholeLevel(*source, 0)};
  const std::vector<BrickKey> wanted = wantedFor(*source, request);
  cache.want(wanted);
  EXPECT_FALSE(cache.waitForWanted());  // not all fit
  BrickCache::Stats s = cache.stats();
  EXPECT_LE(s.peakBytes, budget);
  EXPECT_LE(s.bytes, budget);
  EXPECT_GT(s.loaded, 10u);
  EXPECT_GT(s.refused, 0u);
  // The most wanted were read first: the coarsest level, then the centre.
  for (std::size_t i = 0; i < 10; ++i)
    EXPECT_TRUE(cache.find(wanted[i])) << i;
  // Walking the level box by box, each box fitting, never passes the budget.
  for (std::size_t z = 0; z < 40; z += 8) {
    const BrickRequest slab{0, 0, {0, 0, z, 70, 52, z + 8}};
    cache.want(bricksFor(*source, slab));
    ASSERT_TRUE(cache.waitForWanted()) << z;
    const AssembledView view = assemble(cache, slab);
    EXPECT_TRUE(view.complete()) << z;
    EXPECT_TRUE(sameVoxels(view.channels[1], crop(levelOf(store, 0).volume(1), slab.box)));
  }
  s = cache.stats();
  EXPECT_LE(s.peakBytes, budget);
  EXPECT_GT(s.evicted, 0u);
  // A brick a caller holds still counts.
  const auto held = cache.find(bricksFor(*source, {0, 0, {0, 0, 32, 70, 52, 40}})[0]);
  ASSERT_TRUE(held);
  cache.want(bricksFor(*source, {0, 0, {0, 0, 0, 70, 52, 8}}));
  cache.waitForWanted();
  EXPECT_LE(cache.stats().peakBytes, budget);
}

TEST(Bricks, ABrickThatCannotBeReadIsAnErrorNamingItAndAHole) {
  const fs::path store = smallPyramid("damaged");
  // Channel 0's level-0 chunk (z 1, y 1, x 2) is damaged.
  const fs::path chunk = store / "0" / "0" / "1" / "1" / "2";
  ASSERT_TRUE(fs::exists(chunk)) << chunk;
  std::ofstream(chunk, std::ios::binary | std::ios::trunc) << "not zstd at all";
  const auto source = openBrickSource(store);
  BrickCache cache(source, std::size_t{64} << 20);
  const BrickRequest request{0, 0, wholeLevel(*source, 0)};
  cache.want(wantedFor(*source, request));
  EXPECT_TRUE(cache.waitForWanted());
  EXPECT_EQ(cache.stats().failed, 1u);
  const AssembledView view = assemble(cache, request);
  EXPECT_EQ(view.failed, 1u);
  EXPECT_EQ(view.fine, 2u * 100 - 1);
  ASSERT_EQ(view.errors.size(), 1u);
  EXPECT_NE(view.errors[0].find("damaged.ome.zarr"), std::string::npos) << view.errors[0];
  EXPECT_NE(view.errors[0].find("level 0, time point 1, channel 1, brick (2, 1, 1)"),
            std::string::npos)
      << view.errors[0];
  // The hole: zeros over the brick, where the undamaged store has voxels;
  // the rest as the level.
  const Volume intact = levelOf(smallPyramid("intact"), 0).volume(0).clone();
  const VoxelBox hole{32, 16, 8, 48, 32, 16};
  const auto nonzero = [&](const Volume& v) {
    std::size_t n = 0;
    for (std::size_t z = hole.z0; z < hole.z1; ++z)
      for (std::size_t y = hole.y0; y < hole.y1; ++y)
        for (std::size_t x = hole.x0; x < hole.x1; ++x)
          n += at(v, x, y, z) != 0;
    return n;
  };
  EXPECT_EQ(nonzero(view.channels[0]), 0u);
  EXPECT_GT(nonzero(intact), 0u);
  const VoxelBox after{0, 0, 16, 70, 52, 40};
  EXPECT_TRUE(sameVoxels(crop(view.channels[0], after), crop(intact, after)));
}

TEST(Bricks, TheLevelIsTheCoarsestWhoseVoxelsAreNoLargerThanAPixel) {
  const fs::path store = smallPyramid("footprint");
  const auto source = openBrickSource(store);
  const VoxelBox all = wholeLevel(*source, 0);
  const double s0 = source->levels()[0].spacing.x;
  EXPECT_EQ(levelForFootprint(*source, 0.5 * s0, all, 0), 0u);
  EXPECT_EQ(levelForFootprint(*source, 1.0 * s0, all, 0), 0u);
  EXPECT_EQ(levelForFootprint(*source, 2.5 * s0, all, 0), 1u);
  EXPECT_EQ(levelForFootprint(*source, 100.0 * s0, all, 0), 2u);
  // A bound on the bytes takes a coarser level.
  EXPECT_EQ(levelForFootprint(*source, 0.5 * s0, all, 70 * 52 * 40), 1u);
  EXPECT_EQ(boxAtLevel(*source, {10, 5, 3, 61, 50, 33}, 1), (VoxelBox{5, 2, 1, 31, 25, 17}));
}

// A coarser level knows its finest level's spacing, and a view of it
// measures opacity against that (FrameRequest::opacitySpacing), so that it
// looks like the finest level.
TEST(Bricks, ACoarserLevelIsDrawnWithTheFinestLevelsOpacitySpacing) {
  const fs::path store = test::scratchDir("bricks") / "confocal.ome.zarr";
  fs::remove_all(store);
  SampleOptions s;
  s.size = {64, 64, 16};
  s.channels = 1;  // 0.5 × 0.5 × 2 µm voxels
  PyramidOptions o;
  o.chunks = {8, 16, 16};
  o.levels = 3;
  writePyramid(slabsOf(generateSample(s)), store, o);
  const Dataset coarse = levelOf(store, 1);
  ASSERT_TRUE(coarse.finestSpacing().has_value());
  EXPECT_EQ(*coarse.finestSpacing(), (glm::dvec3{0.5, 0.5, 2.0}));
  EXPECT_EQ(coarse.spacing(), (glm::dvec3{1.0, 1.0, 2.0}));
  EXPECT_FALSE(levelOf(store, 0).finestSpacing().has_value());
  for (std::size_t level : {0u, 2u}) {
    ProjectScene scene;
    DataSource source;
    source.paths = {store.string()};
    source.level = level;
    addDataset(scene, source);
    EXPECT_FLOAT_EQ(viewRequest(scene, 0, 64, 64).opacitySpacing, level == 0 ? 0.0f : 0.5f)
        << level;
  }
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

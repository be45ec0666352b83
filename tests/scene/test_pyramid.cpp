// Multiscale OME-Zarr written slab by slab (scene/Pyramid): the levels
// against the whole volume halved at once, read back through the reader,
// and what cancelling, a failing source and an existing store leave.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <memory>
#include <mutex>
#include <thread>

#include "core/Error.h"
#include "io/ReaderRegistry.h"
#include "process/Downsample.h"
#include "process/SampleGenerator.h"
#include "process/Task.h"
#include "scene/ProjectScene.h"
#include "scene/Pyramid.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

namespace fs = std::filesystem;

// Two channels of a small odd-sized sample, 16 bits in channel 1's shape.
Dataset smallSample() {
  SampleOptions o;
  o.size = {45, 38, 27};
  o.channels = 2;
  o.seed = 5;
  return generateSample(o);
}

// A source that counts its reads and fails at slab `failAt`.
class CountingSlabs final : public SlabSource {
 public:
  CountingSlabs(std::shared_ptr<const SlabSource> inner, std::size_t failAt)
      : inner_(std::move(inner)), failAt_(failAt) {}
  std::vector<Volume> readSlab(std::size_t frame, std::size_t z0, std::size_t z1) const override {
    if (reads_++ == failAt_)
      throw Error(ErrorCode::Corrupt, "source.tif", "plane " + std::to_string(z0) + " is damaged");
    return inner_->readSlab(frame, z0, z1);
  }
  std::size_t reads() const { return reads_; }

 private:
  std::shared_ptr<const SlabSource> inner_;
  std::size_t failAt_;
  mutable std::atomic<std::size_t> reads_{0};
};

void expectSameVoxels(const Volume& a, const Volume& b, const std::string& what) {
  ASSERT_EQ(a.extent(), b.extent()) << what;
  ASSERT_EQ(a.type(), b.type()) << what;
  EXPECT_TRUE(std::equal(a.bytes().begin(), a.bytes().end(), b.bytes().begin())) << what;
}

TEST(Pyramid, LevelsHalveXYAndZOnlyOnceItIsNotCoarser) {
  PyramidOptions o;
  o.chunks = {16, 16, 16};
  const auto levels = planPyramid({200, 150, 37}, {0.5, 0.5, 2.0}, o);
  ASSERT_EQ(levels.size(), 5u);  // until x and y fit in a chunk: 200 100 50 25 13
  EXPECT_EQ(levels[1].extent, (Extent{100, 75, 37}));
  EXPECT_FALSE(levels[1].halvedZ);
  EXPECT_EQ(levels[2].extent, (Extent{50, 38, 37}));
  EXPECT_FALSE(levels[2].halvedZ);  // z 2 µm is coarser than 1 µm
  EXPECT_EQ(levels[3].extent, (Extent{25, 19, 19}));
  EXPECT_TRUE(levels[3].halvedZ);  // 2 µm against 2 µm
  EXPECT_EQ(levels[4].extent, (Extent{13, 10, 10}));
  EXPECT_DOUBLE_EQ(levels[4].spacing.x, 8.0);
  EXPECT_DOUBLE_EQ(levels[4].spacing.z, 8.0);
  o.levels = 2;
  EXPECT_EQ(planPyramid({200, 150, 37}, {0.5, 0.5, 2.0}, o).size(), 2u);
}

// Chunks 5 deep: slabs of an odd depth, so the planes paired across two
// slabs go through the level's held-back plane; the levels equal the whole
// volume halved at once, and the reader reads each back.
TEST(Pyramid, SlabBySlabLevelsEqualTheWholeVolumeHalved) {
  const Dataset sample = smallSample();
  const fs::path out = test::scratchDir("pyramid-levels") / "s.ome.zarr";
  fs::remove_all(out);
  PyramidOptions o;
  o.chunks = {5, 16, 12};
  o.levels = 4;
  Dataset copy(sample.channels(), 1);
  for (std::size_t c = 0; c < 2; ++c)
    copy.setVolume(c, 0, sample.volume(c).clone());
  const PyramidReport report = writePyramid(slabsOf(std::move(copy)), out, o);
  ASSERT_EQ(report.levels.size(), 4u);
  EXPECT_EQ(report.bytesIn, sample.byteSize());
  EXPECT_GT(report.bytesOut, 0u);
  EXPECT_FALSE(fs::exists(out.parent_path() / "s.ome.zarr.partial"));

  std::vector<Volume> expected;
  for (std::size_t c = 0; c < 2; ++c)
    expected.push_back(sample.volume(c).clone());
  for (std::size_t l = 0; l < report.levels.size(); ++l) {
    ReadOptions r;
    r.level = l;
    const Dataset level = openDataset(out, r);
    ASSERT_EQ(level.channelCount(), 2u);
    EXPECT_EQ(level.extent(), report.levels[l].extent);
    EXPECT_DOUBLE_EQ(level.spacing().x, report.levels[l].spacing.x);
    EXPECT_DOUBLE_EQ(level.spacing().z, report.levels[l].spacing.z);
    for (std::size_t c = 0; c < 2; ++c) {
      if (l > 0)
        expected[c] = downsample(expected[c], Reduction::Mean, report.levels[l].halvedZ);
      expectSameVoxels(level.volume(c), expected[c],
                       "level " + std::to_string(l) + " channel " + std::to_string(c));
    }
  }
  const Dataset back = openDataset(out);
  EXPECT_EQ(back.channels()[0].name, "Fibres");
  ASSERT_TRUE(back.channels()[1].color);
  EXPECT_FLOAT_EQ(back.channels()[1].color->g, 0.0f);  // nuclei magenta
}

TEST(Pyramid, ASampleDrawnSlabBySlabIsTheSampleDrawnWhole) {
  SampleOptions o;
  o.size = {61, 40, 33};
  o.channels = 3;
  const Dataset whole = generateSample(o);
  const SlabSeries series = sampleSeries(o);
  for (auto [z0, z1] : {std::pair<std::size_t, std::size_t>{0, 7}, {7, 19}, {19, 33}, {32, 33}}) {
    const std::vector<Volume> slab = series.slabs->readSlab(0, z0, z1);
    ASSERT_EQ(slab.size(), 3u);
    for (std::size_t c = 0; c < 3; ++c) {
      const Volume& v = whole.volume(c);
      const std::size_t plane = v.extent().x * v.extent().y;
      ASSERT_EQ(slab[c].extent().z, z1 - z0);
      EXPECT_TRUE(std::equal(slab[c].bytes().begin(), slab[c].bytes().end(),
                             v.bytes().begin() + static_cast<std::ptrdiff_t>(z0 * plane)))
          << "planes " << z0 << " to " << z1 << " of channel " << c;
    }
  }
}

TEST(Pyramid, LabelsAreDownsampledByTheirMostFrequentValue) {
  Volume labels = Volume::zeros(VoxelType::UInt8, {4, 2, 2});
  // Block x 0..1: 3 × 7, 5 × 2 → 2; block x 2..3: 4 × 9 and 4 × 4 tie → 4.
  auto v = labels.voxels<std::uint8_t>();
  for (std::size_t z = 0; z < 2; ++z)
    for (std::size_t y = 0; y < 2; ++y)
      for (std::size_t x = 0; x < 4; ++x)
        v[labels.index(x, y, z)] =
            x < 2 ? (labels.index(x, y, z) % 3 == 0 ? 7 : 2) : (z == 0 ? 9 : 4);
  std::size_t sevens = 0;
  for (std::size_t z = 0; z < 2; ++z)
    for (std::size_t y = 0; y < 2; ++y)
      for (std::size_t x = 0; x < 2; ++x)
        sevens += v[labels.index(x, y, z)] == 7;
  ASSERT_EQ(sevens, 3u);
  const Volume mode = downsample(labels, Reduction::Mode, true);
  ASSERT_EQ(mode.extent(), (Extent{2, 1, 1}));
  EXPECT_EQ(mode.voxels<std::uint8_t>()[0], 2);
  EXPECT_EQ(mode.voxels<std::uint8_t>()[1], 4);
  const Volume mean = downsample(labels, Reduction::Mean, true);
  EXPECT_EQ(mean.voxels<std::uint8_t>()[1], 7);  // (4 × 9 + 4 × 4) / 8 = 6.5, half up
}

TEST(Pyramid, ACancelledOrFailedConversionLeavesNoStore) {
  const fs::path dir = test::scratchDir("pyramid-cancel");
  const fs::path out = dir / "c.ome.zarr";
  fs::remove_all(out);
  SampleOptions s;
  s.size = {40, 30, 24};
  s.channels = 1;
  PyramidOptions o;
  o.chunks = {4, 16, 16};

  Task task([&task](double f) {
    if (f > 0.3)
      task.cancel();
  });
  EXPECT_THROW(writePyramid(sampleSeries(s), out, o, task), Cancelled);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(dir / "c.ome.zarr.partial"));

  auto failing = [&s] {
    SlabSeries series = sampleSeries(s);
    series.slabs = std::make_shared<CountingSlabs>(series.slabs, 3);
    return series;
  };
  try {
    writePyramid(failing(), out, o);
    FAIL() << "a failing source must fail the conversion";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::Corrupt);
    EXPECT_NE(std::string(e.what()).find("plane 12 is damaged"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(dir / "c.ome.zarr.partial"));

  // An existing store is kept unless replaced, and replaced only whole.
  writePyramid(sampleSeries(s), out, o);
  ASSERT_TRUE(fs::exists(out / ".zattrs"));
  EXPECT_THROW(writePyramid(sampleSeries(s), out, o), Error);
  EXPECT_TRUE(fs::exists(out / ".zattrs"));
  o.overwrite = true;
  EXPECT_THROW(writePyramid(failing(), out, o), Error);
  EXPECT_TRUE(fs::exists(out / ".zattrs"));
  s.size = {20, 30, 24};
  writePyramid(sampleSeries(s), out, o);
  EXPECT_EQ(openDataset(out).extent(), (Extent{20, 30, 24}));
}

// A source that notes the threads its slabs are read on.
class ThreadNotingSlabs final : public SlabSource {
 public:
  explicit ThreadNotingSlabs(std::shared_ptr<const SlabSource> inner) : inner_(std::move(inner)) {}
  std::vector<Volume> readSlab(std::size_t frame, std::size_t z0, std::size_t z1) const override {
    {
      const std::lock_guard lock(mutex_);
      threads_.push_back(std::this_thread::get_id());
    }
    return inner_->readSlab(frame, z0, z1);
  }
  // Whether every slab was read on `thread`.
  bool allOn(std::thread::id thread) const {
    const std::lock_guard lock(mutex_);
    return !threads_.empty() &&
           std::all_of(threads_.begin(), threads_.end(), [&](auto t) { return t == thread; });
  }

 private:
  std::shared_ptr<const SlabSource> inner_;
  mutable std::mutex mutex_;
  mutable std::vector<std::thread::id> threads_;
};

// A slab of the small sample, 5 planes deep, is 45 × 38 × 2 × 5 = 17,100
// bytes: reading ahead wants 2.5 of them within half the limit, writing
// 1.75 within the limit.
TEST(Pyramid, SlabsAreReadAheadOnlyWhereTheMemoryLimitLeavesRoomAndRefusedWhereNoneFits) {
  const fs::path dir = test::scratchDir("pyramid-memory");
  const fs::path out = dir / "m.ome.zarr";
  const Dataset sample = smallSample();
  PyramidOptions o;
  o.chunks = {5, 16, 12};
  o.levels = 2;
  o.overwrite = true;
  auto write = [&](std::size_t limit) {
    Dataset copy(sample.channels(), 1);
    for (std::size_t c = 0; c < 2; ++c)
      copy.setVolume(c, 0, sample.volume(c).clone());
    SlabSeries series = slabsOf(std::move(copy));
    auto noting = std::make_shared<ThreadNotingSlabs>(series.slabs);
    series.slabs = noting;
    o.memoryLimit = limit;
    const PyramidReport report = writePyramid(series, out, o);
    return std::pair(report, noting->allOn(std::this_thread::get_id()));
  };
  const auto [ample, ampleHere] = write(100'000);
  EXPECT_TRUE(ample.readAhead);
  EXPECT_FALSE(ampleHere);  // the next slab read on another thread
  const auto [tight, tightHere] = write(40'000);
  EXPECT_FALSE(tight.readAhead);
  EXPECT_TRUE(tightHere);  // each slab read when it is written, on this thread
  for (std::size_t l = 0; l < 2; ++l) {
    ReadOptions r;
    r.level = l;
    const Dataset level = openDataset(out, r);
    for (std::size_t c = 0; c < 2; ++c) {
      const Volume expected =
          l == 0 ? sample.volume(c).clone()
                 : downsample(sample.volume(c), Reduction::Mean, tight.levels[1].halvedZ);
      expectSameVoxels(level.volume(c), expected,
                       "level " + std::to_string(l) + " channel " + std::to_string(c));
    }
  }
  fs::remove_all(out);
  try {
    write(20'000);
    FAIL() << "slabs larger than the limit must be refused";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::TooLarge);
    const std::string what = e.what();
    EXPECT_NE(what.find("5 planes of 45 × 38 × 2 channels"), std::string::npos) << what;
    EXPECT_NE(what.find("--chunks 2,Y,X"), std::string::npos) << what;
  }
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(dir / "m.ome.zarr.partial"));
}

// The sample's levels are means of its voxels: on their own, the finer
// levels' fibres (channel 0) come out at opacity 0.03 against 0.068 at
// level 0, with 2.4 times the light, and the coarsest at 0.245; channel 2
// gets no light at levels 1 to 3 (10 at level 0). Started from a sample of
// the finest voxels and metered with the range their means narrow to, the
// levels start close to level 0.
TEST(Pyramid, ACoarserLevelStartsWithTheLooksOfItsFinest) {
  SampleOptions s;
  s.size = {256, 256, 80};
  const fs::path out = test::scratchDir("pyramid-looks") / "l.ome.zarr";
  PyramidOptions o;
  o.chunks = {32, 32, 32};
  o.overwrite = true;
  const PyramidReport report = writePyramid(sampleSeries(s), out, o);
  ASSERT_EQ(report.levels.size(), 4u);
  const auto starting = [&](std::size_t level) {
    ReadOptions r;
    r.level = level;
    return startingChannelSettings(openDataset(out, r), UserDefaults{});
  };
  const std::vector<ChannelSettings> finest = starting(0);
  for (std::size_t l = 1; l < 4; ++l) {
    const std::vector<ChannelSettings> level = starting(l);
    ASSERT_EQ(level.size(), 3u);
    for (std::size_t c = 0; c < 3; ++c) {
      const std::string what = "level " + std::to_string(l) + " channel " + std::to_string(c);
      EXPECT_NEAR(level[c].alpha, finest[c].alpha, 0.25 * finest[c].alpha) << what;
      if (l < 3) {  // the coarsest, 8 times finer voxels' means, is metered further off
        EXPECT_LT(level[c].luminance, 1.3f * finest[c].luminance) << what;
        EXPECT_GT(level[c].luminance, finest[c].luminance / 1.3f) << what;
      }
    }
  }
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

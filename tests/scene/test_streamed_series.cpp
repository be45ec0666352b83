// A time series larger than its memory budget plays through: the scene
// streams it (Dataset::streamed), the renderer lets go of the copies of
// time points the series let go, and resident memory stays bounded.
#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "core/ProcessInfo.h"
#include "io/MemoryBudget.h"
#include "process/AutoLevels.h"
#include "render/CpuRenderer.h"
#include "scene/ProjectScene.h"
#include "support/Sanitizers.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

namespace fs = std::filesystem;

constexpr std::size_t kX = 128, kY = 128, kZ = 32, kChannels = 2, kFrames = 48;
constexpr std::size_t kFrameBytes = kX * kY * kZ * kChannels * 2;  // 2 MiB

std::uint16_t value(std::size_t x, std::size_t y, std::size_t z, std::size_t c, std::size_t t) {
  return static_cast<std::uint16_t>((x + y + 2 * z + 7 * t + 100 * c) & 0xfff);
}

// A raw 16-bit NRRD, channels fastest, time slowest, written a time point
// at a time.
fs::path writeSeries(const fs::path& dir) {
  const fs::path file = dir / "series.nrrd";
  std::ofstream out(file, std::ios::binary);
  out << "NRRD0004\ntype: ushort\nencoding: raw\nendian: little\ndimension: 5\n"
      << "sizes: " << kChannels << " " << kX << " " << kY << " " << kZ << " " << kFrames
      << "\nkinds: vector domain domain domain time\nspacings: NaN 0.5 0.5 1.5 NaN\n\n";
  std::vector<std::uint16_t> frame(kFrameBytes / 2);
  for (std::size_t t = 0; t < kFrames; ++t) {
    std::size_t i = 0;
    for (std::size_t z = 0; z < kZ; ++z)
      for (std::size_t y = 0; y < kY; ++y)
        for (std::size_t x = 0; x < kX; ++x)
          for (std::size_t c = 0; c < kChannels; ++c)
            frame[i++] = value(x, y, z, c, t);
    out.write(reinterpret_cast<const char*>(frame.data()),
              static_cast<std::streamsize>(kFrameBytes));
  }
  return file;
}

// This process's resident memory (VmRSS), in bytes.
std::size_t residentMemory() {
  return processStatusBytes("VmRSS:");
}

// Freed memory waits in ASan's quarantine.
constexpr bool kSanitized = test::kAddressSanitizer;

TEST(StreamedSeries, PlaysASeriesLargerThanItsBudgetInBoundedMemory) {
  const fs::path dir = test::scratchDir("streamed-series");
  const fs::path file = writeSeries(dir);
  const std::size_t budget = 3 * kFrameBytes;  // 6 MiB of a 96 MiB series
  setDefaultFrameBudget(budget);

  Project project;
  ProjectDataset ds;
  ds.source.paths = {file.string()};
  project.datasets.push_back(ds);
  ProjectView view;
  view.datasets = {0};
  project.views.push_back(view);
  ProjectScene scene = loadScene(project);
  ASSERT_TRUE(scene.datasets[0].data) << scene.datasets[0].problem;
  Dataset& data = *scene.datasets[0].data;
  ASSERT_TRUE(data.isStreamed());
  ASSERT_EQ(data.frameCount(), kFrames);
  EXPECT_EQ(data.byteSize(), kFrames * kFrameBytes);
  EXPECT_EQ(data.frameBudget(), budget);

  CpuRenderer renderer;
  const std::size_t baseline = residentMemory();
  std::size_t peak = baseline;
  for (std::size_t loop = 0; loop < 2; ++loop) {
    for (std::size_t t = 0; t < kFrames; ++t) {
      scene.project.datasets[0].frame = t;
      showTimePoints(scene, 1, true);
      ASSERT_LE(data.residentBytes(), budget);
      // The time point shown holds its own voxels.
      const Volume& v = data.volume(1, t);
      ASSERT_EQ(v.voxels<std::uint16_t>()[v.index(5, 9, 20)], value(5, 9, 20, 1, t));
      const Image image = renderer.render(viewRequest(scene, 0, 96, 96));
      ASSERT_EQ(image.width, 96u);
      peak = std::max(peak, residentMemory());
    }
  }
  // Every time point was read; none but the last few stayed.
  EXPECT_GE(data.framesRead(), 2 * kFrames);
  const double grew = static_cast<double>(peak - baseline);
  std::printf("resident memory grew by %.1f MiB playing a %.0f MiB series (budget %.0f MiB)\n",
              grew / 1048576.0, static_cast<double>(kFrames * kFrameBytes) / 1048576.0,
              static_cast<double>(budget) / 1048576.0);
  if (!kSanitized) {
    // The budget, the renderer's copies of what it draws and what the
    // loader reads ahead: far below the series.
    EXPECT_LT(grew, 40.0 * 1048576.0);
  }
  setDefaultFrameBudget(0);
}

// A series that bleaches: each time point dimmer than the one before.
TEST(StreamedSeries, LevelsPerTimePointFollowEachTimePoint) {
  constexpr std::size_t kPoints = 3;
  Dataset data({ChannelInfo{}}, kPoints);
  for (std::size_t t = 0; t < kPoints; ++t) {
    Volume v = Volume::zeros(VoxelType::UInt16, {32, 32, 8});
    auto voxels = v.voxels<std::uint16_t>();
    for (std::size_t i = 0; i < voxels.size(); ++i) {
      const bool bright = (i / 32) % 32 > 12 && (i / 32) % 32 < 20 && i % 32 > 10 && i % 32 < 20;
      voxels[i] = static_cast<std::uint16_t>((bright ? 4000 : 100 + i % 7 * 10) / (t + 1));
    }
    data.setVolume(0, t, std::move(v));
  }
  ProjectScene scene;
  ProjectDataset ds;
  ds.channels.resize(1);
  ds.channels[0].rangeMin = 0;
  ds.channels[0].rangeMax = 4000;
  scene.project.datasets.push_back(ds);
  ProjectView view;
  view.datasets = {0};
  scene.project.views.push_back(view);
  scene.datasets.push_back(SceneDataset{std::move(data), {}});

  auto range = [&](std::size_t t) {
    scene.project.datasets[0].frame = t;
    const FrameRequest r = viewRequest(scene, 0, 16, 16);
    return std::pair{r.channels.at(0).settings.rangeMin, r.channels.at(0).settings.rangeMax};
  };
  // Off: the channel's own range at every time point.
  EXPECT_EQ(range(0), (std::pair{0.0f, 4000.0f}));
  EXPECT_EQ(range(2), (std::pair{0.0f, 4000.0f}));
  // On: each time point's auto levels, which fall as it bleaches.
  scene.project.datasets[0].channels[0].levelsPerTimePoint = true;
  const auto first = range(0), last = range(2);
  const AutoLevels own = autoLevels(scene.datasets[0].data->volume(0, 2));
  EXPECT_FLOAT_EQ(last.first, static_cast<float>(own.low));
  EXPECT_FLOAT_EQ(last.second, static_cast<float>(own.high));
  EXPECT_GT(first.second, 2.5f * last.second);
  EXPECT_LE(scene.levels->size(), kPoints);
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

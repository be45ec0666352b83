// Loading, rendering and cancelling at once, as the viewer does them on its
// loader thread and its views: several scenes read and drawn on threads of
// their own while another load is cancelled half-way. Each picture must be
// the one drawn alone, and the cancelled load must end with Error(Cancelled).
// ThreadSanitizer runs this suite (./dev test --thread).
#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <thread>
#include <vector>

#include "core/Error.h"
#include "io/ImageJWriter.h"
#include "process/SampleGenerator.h"
#include "render/cpu/CpuRayCaster.h"
#include "scene/ProjectScene.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

namespace fs = std::filesystem;

class Concurrency : public ::testing::Test {
 public:
  static void SetUpTestSuite() {
    dir_ = test::scratchDir("concurrency-" + std::to_string(::getpid()));
    for (unsigned i = 0; i < 3; ++i) {
      SampleOptions o;
      o.size = {40 + 8 * i, 36, 12 + 2 * i};
      o.channels = 2 + i % 2;
      o.seed = 20 + i;
      const fs::path file = dir_ / ("sample" + std::to_string(i) + ".tif");
      writeImageJHyperstack(generateSample(o), file);
      files_.push_back(file);
    }
  }

  static ProjectScene sceneOf(const fs::path& file,
                              const std::function<bool(double)>& progress = {}) {
    Project project;
    ProjectDataset dataset;
    dataset.source.paths = {file.string()};
    project.datasets.push_back(dataset);
    ProjectView view;
    view.datasets = {0};
    project.views.push_back(view);
    return loadScene(project, {}, progress);
  }

  // The scene of `file` drawn from three directions by the CPU ray caster.
  static std::vector<Image> pictures(const fs::path& file) {
    ProjectScene scene = sceneOf(file);
    CpuRayCaster renderer;
    std::vector<Image> out;
    for (float angle : {0.0f, 40.0f, 80.0f}) {
      scene.project.views[0].settings.camera.rotation = {20.0f, angle, 0.0f};
      out.push_back(renderView(renderer, scene, 0, 48, 40));
    }
    return out;
  }

  static fs::path dir_;
  static std::vector<fs::path> files_;
};
fs::path Concurrency::dir_;
std::vector<fs::path> Concurrency::files_;

TEST_F(Concurrency, ScenesLoadedAndDrawnTogetherGiveThePicturesDrawnAlone) {
  std::vector<std::vector<Image>> alone;
  for (const fs::path& f : files_)
    alone.push_back(pictures(f));

  std::vector<std::vector<Image>> together(files_.size());
  std::atomic<bool> cancelledAsked{false};
  std::atomic<int> cancelledCode{-1};
  {
    std::vector<std::jthread> threads;
    for (std::size_t i = 0; i < files_.size(); ++i)
      threads.emplace_back([&, i] { together[i] = pictures(files_[i]); });
    // Meanwhile a load stopped at its first progress report.
    threads.emplace_back([&] {
      try {
        (void)sceneOf(files_[0], [&](double) {
          cancelledAsked = true;
          return false;
        });
      } catch (const Error& e) {
        cancelledCode = static_cast<int>(e.code());
      }
    });
  }
  EXPECT_TRUE(cancelledAsked.load());
  EXPECT_EQ(cancelledCode.load(), static_cast<int>(ErrorCode::Cancelled));
  for (std::size_t i = 0; i < files_.size(); ++i) {
    ASSERT_EQ(together[i].size(), alone[i].size());
    for (std::size_t k = 0; k < alone[i].size(); ++k)
      EXPECT_EQ(together[i][k].rgba, alone[i][k].rgba) << "scene " << i << ", picture " << k;
  }
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

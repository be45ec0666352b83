// Projects through the front door: `render --save-project`, rendering a
// project, `apply` over the real data, presets and user defaults.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "io/PngFile.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

namespace fs = std::filesystem;

int fluxel(const std::string& args, const fs::path& config, std::string* log) {
  return test::runFluxel(args, config, log);
}

std::string q(const fs::path& p) {
  return test::shellQuote(p.string());
}

nlohmann::json readJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

class ProjectCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::scratchDir(std::string("cli-project-") +
                            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    config_ = dir_ / "config";
    std::string log;
    ASSERT_EQ(fluxel("sample " + q(dir_ / "s.tif") + " --size 56,52,20", config_, &log), 0) << log;
  }
  int run(const std::string& args, std::string* log) { return fluxel(args, config_, log); }
  fs::path dir_, config_;
};

TEST_F(ProjectCli, ASavedProjectRendersTheSamePicture) {
  std::string log;
  ASSERT_EQ(run("render " + q(dir_ / "s.tif") +
                    " --width 96 --height 80 --mode layered --set camera.rotation=20,-35,0 "
                    "--set channel.1.gamma=1.6 --save-project " +
                    q(dir_ / "p.fluxel") + " -o " + q(dir_ / "a.png"),
                &log),
            0)
      << log;
  ASSERT_EQ(
      run("render " + q(dir_ / "p.fluxel") + " --width 96 --height 80 -o " + q(dir_ / "b.png"),
          &log),
      0)
      << log;
  ASSERT_EQ(run("render " + q(dir_ / "p.fluxel") + " --view-index 0 --width 96 --height 80 -o " +
                    q(dir_ / "c.png"),
                &log),
            0)
      << log;
  const Image a = readPng(dir_ / "a.png");
  EXPECT_EQ(a.rgba, readPng(dir_ / "b.png").rgba);
  EXPECT_EQ(a.rgba, readPng(dir_ / "c.png").rgba);
  EXPECT_GT(test::meanBrightness(a), 1.0);
  const nlohmann::json p = readJson(dir_ / "p.fluxel");
  EXPECT_EQ(p["format"], "fluxel-project");
  EXPECT_EQ(p["views"][0]["mode"], "layered");
  EXPECT_FLOAT_EQ(p["datasets"][0]["channels"][1]["gamma"].get<float>(), 1.6f);
  EXPECT_EQ(p["datasets"][0]["paths"][0]["relative"], "s.tif");
  // No view 3 in a one-view project: a clear error, not a crash.
  EXPECT_NE(run("render " + q(dir_ / "p.fluxel") + " --view-index 3 -o " + q(dir_ / "d.png"), &log),
            0);
  EXPECT_NE(log.find("no view 3"), std::string::npos) << log;
}

TEST_F(ProjectCli, AProjectWithMissingDataSaysWhichFile) {
  std::string log;
  ASSERT_EQ(run("render " + q(dir_ / "s.tif") + " --width 32 --height 32 --save-project " +
                    q(dir_ / "p.fluxel") + " -o " + q(dir_ / "a.png"),
                &log),
            0)
      << log;
  fs::create_directories(dir_ / "moved");
  fs::rename(dir_ / "s.tif", dir_ / "moved" / "s.tif");
  EXPECT_NE(run("render " + q(dir_ / "p.fluxel") + " -o " + q(dir_ / "b.png"), &log), 0);
  EXPECT_NE(log.find("data file missing: " + (dir_ / "s.tif").string()), std::string::npos) << log;
  // Views numbered as the viewer shows them.
  EXPECT_NE(log.find("View 1 shows dataset 's.tif'"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir_ / "b.png"));
}

TEST_F(ProjectCli, PresetsAndUserDefaultsCarryALookToNewData) {
  std::string log;
  ASSERT_EQ(run("defaults set gamma=2 mode=composite", &log), 0) << log;
  ASSERT_EQ(run("render " + q(dir_ / "s.tif") + " --width 32 --height 32 --save-project " +
                    q(dir_ / "p.fluxel") + " -o " + q(dir_ / "a.png") +
                    " --set channel.0.color=0.2,0.4,0.6",
                &log),
            0)
      << log;
  nlohmann::json p = readJson(dir_ / "p.fluxel");
  EXPECT_EQ(p["datasets"][0]["channels"][2]["gamma"], 2.0);
  EXPECT_EQ(p["views"][0]["mode"], "composite");
  ASSERT_EQ(run("render " + q(dir_ / "s.tif") +
                    " --no-user-defaults --width 32 --height 32 --save-project " +
                    q(dir_ / "plain.fluxel") + " -o " + q(dir_ / "b.png"),
                &log),
            0)
      << log;
  EXPECT_EQ(readJson(dir_ / "plain.fluxel")["datasets"][0]["channels"][2]["gamma"], 1.0);

  ASSERT_EQ(run("preset save blue-ish " + q(dir_ / "p.fluxel") + " --channel 0", &log), 0) << log;
  ASSERT_EQ(run("preset list", &log), 0) << log;
  EXPECT_NE(log.find("blue-ish"), std::string::npos) << log;
  ASSERT_EQ(run("render " + q(dir_ / "s.tif") + " --preset blue-ish@2 --width 32 --height 32 " +
                    "--save-project " + q(dir_ / "with-preset.fluxel") + " -o " + q(dir_ / "c.png"),
                &log),
            0)
      << log;
  p = readJson(dir_ / "with-preset.fluxel");
  EXPECT_EQ(p["datasets"][0]["channels"][2]["color"], nlohmann::json({0.2, 0.4, 0.6}));
  EXPECT_NE(p["datasets"][0]["channels"][1]["color"], nlohmann::json({0.2, 0.4, 0.6}));
  EXPECT_NE(
      run("render " + q(dir_ / "s.tif") + " --preset nonexistent -o " + q(dir_ / "d.png"), &log),
      0);
}

// The comparison workflow on the real files: one project's look applied to
// the other samples, one image each and a sheet side by side.
TEST_F(ProjectCli, ApplyRendersEverySampleAndASheet) {
  const fs::path nucleus = test::sharedData() / "imagej/nucleus_confocal_widefield_2ch.tif";
  const fs::path spots = test::sharedData() / "imagej/spots_2ch.tif";
  const fs::path cells = test::sharedData() / "planes/cellfinder_crop";
  if (!fs::exists(nucleus) || !fs::exists(spots) || !fs::exists(cells))
    GTEST_SKIP() << "the shared data are not here";
  std::string log;
  ASSERT_EQ(run("render " + q(nucleus) +
                    " --width 64 --height 64 --set camera.rotation=20,30,0 "
                    "--save-project " +
                    q(dir_ / "n.fluxel") + " -o " + q(dir_ / "n.png"),
                &log),
            0)
      << log;
  ASSERT_EQ(run("apply " + q(dir_ / "n.fluxel") + " --to " + q(spots) + " " + q(cells) +
                    " --levels auto --width 80 --height 64 -o " + q(dir_ / "out"),
                &log),
            0)
      << log;
  const Image sheet = readPng(dir_ / "out" / "sheet.png");
  EXPECT_EQ(sheet.height, 64u + 16u);
  EXPECT_EQ(sheet.width, 3u * 80u + 4u * 8u);
  const nlohmann::json listing = readJson(dir_ / "out" / "sheet.json");
  ASSERT_EQ(listing["left_to_right"].size(), 3u);
  EXPECT_EQ(listing["left_to_right"][1]["image"], "spots_2ch.png");
  for (const char* name : {"project.png", "spots_2ch.png", "cellfinder_crop.png"}) {
    const Image image = readPng(dir_ / "out" / name);
    EXPECT_EQ(image.width, 80u) << name;
    EXPECT_GT(test::meanBrightness(image), 0.05) << name << " is black";
  }
}

// A wild type and a mutant seen through the same region: apply carries the
// shape, the region and the culling to the other sample.
TEST_F(ProjectCli, ApplyCarriesMeshesRegionsAndCulling) {
  std::string log;
  for (const char* name : {"wild.tif", "mutant.tif"}) {
    ASSERT_EQ(
        run("sample " + q(dir_ / name) + " --size 48,40,20 --seed " + (name[0] == 'w' ? "1" : "2"),
            &log),
        0)
        << log;
  }
  const std::string look =
      " --width 64 --height 64 --renderer cpu --shape "
      "'ellipsoid centre=12,10,20 size=16,16,30' --region mesh:0 "
      "--set mesh.0.visible=false";
  ASSERT_EQ(run("render " + q(dir_ / "wild.tif") + look + " --save-project " +
                    q(dir_ / "whole.fluxel") + " -o " + q(dir_ / "whole.png"),
                &log),
            0)
      << log;
  ASSERT_EQ(run("render " + q(dir_ / "wild.tif") + look + " --set cull=inside --save-project " +
                    q(dir_ / "cut.fluxel") + " -o " + q(dir_ / "cut.png"),
                &log),
            0)
      << log;
  for (const char* project : {"whole", "cut"}) {
    ASSERT_EQ(run("apply " + q(dir_ / (std::string(project) + ".fluxel")) + " --to " +
                      q(dir_ / "mutant.tif") + " --renderer cpu --width 64 --height 64 -o " +
                      q(dir_ / project),
                  &log),
              0)
        << log;
  }
  // The mutant, culled as the project says, and whole otherwise.
  const Image whole = readPng(dir_ / "whole" / "mutant.png");
  const Image cut = readPng(dir_ / "cut" / "mutant.png");
  std::size_t changed = 0;
  for (std::size_t i = 0; i < whole.rgba.size(); ++i)
    changed += whole.rgba[i] != cut.rgba[i] ? 1 : 0;
  EXPECT_GT(changed, 200u);
  EXPECT_EQ(readPng(dir_ / "cut" / "project.png").rgba, readPng(dir_ / "cut.png").rgba);
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

// A pyramid opens at the level the picture needs: the coarsest whose larger
// xy side has a voxel per pixel of the output, among the levels that fit in
// memory (ReadOptions::detailPixels, setDefaultDetailPixels); zoomed in,
// the part in view at the level its pixels need (scene/ViewDetail.h).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "io/PngFile.h"
#include "io/ReaderRegistry.h"
#include "render/ImageCompare.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

namespace fs = std::filesystem;

std::string quoted(const fs::path& p) {
  return test::shellQuote(p.string());
}

int fluxel(const std::string& args, std::string* output) {
  return test::runCommand(
      "env -u DISPLAY -u WAYLAND_DISPLAY XDG_CONFIG_HOME=" + quoted(test::emptyConfigDir()) + " " +
          quoted(test::fluxelBinary()) + " " + args,
      output);
}

std::string bytesOf(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Each test writes its own store: ctest runs them side by side.
class PyramidDetail : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::scratchDir("pyramid_detail");
    store_ = dir_ / "s.ome.zarr";
    std::string out;
    // Levels of 256, 128 and 64 voxels across (until x and y fit a chunk).
    ASSERT_EQ(
        fluxel("sample --size 256,256,32 --channels 2 --overwrite --zarr " + quoted(store_), &out),
        0)
        << out;
  }
  void TearDown() override { setDefaultDetailPixels(0); }
  fs::path dir_, store_;
};

TEST_F(PyramidDetail, TheCoarsestLevelWithAVoxelPerPixelIsRead) {
  const auto side = [this](const ReadOptions& o) { return openDataset(store_, o).extent().x; };
  ReadOptions o;
  EXPECT_EQ(side(o), 256u);  // no detail asked for: the finest that fits
  o.detailPixels = 100;
  EXPECT_EQ(side(o), 128u);
  o.detailPixels = 128;
  EXPECT_EQ(side(o), 128u);
  o.detailPixels = 129;
  EXPECT_EQ(side(o), 256u);
  o.detailPixels = 10;
  EXPECT_EQ(side(o), 64u);
  o.detailPixels = 4096;  // more than any level: the finest
  EXPECT_EQ(side(o), 256u);
  // The process's default where the options say nothing; a level asked for wins.
  setDefaultDetailPixels(60);
  EXPECT_EQ(side(ReadOptions{}), 64u);
  ReadOptions asked;
  asked.level = 0;
  EXPECT_EQ(side(asked), 256u);
  // A memory limit whose quarter is below a level takes a coarser one:
  // level 1 (2 channels of 128 × 128 × 32) fits a quarter, level 0 not.
  setDefaultDetailPixels(200);
  ReadOptions small;
  small.memoryLimit = 4 * 2 * 128 * 128 * 32;
  EXPECT_EQ(side(small), 128u);
  // Not even the coarsest (2 × 64 × 64 × 32) fits a quarter: the levels
  // that fit all of it.
  small.memoryLimit = 2 * 2 * 64 * 64 * 32;
  EXPECT_EQ(side(small), 64u);
}

TEST_F(PyramidDetail, RenderOpensTheLevelForItsOutputSize) {
  std::string out;
  const auto render = [&](const std::string& args, const std::string& name) {
    const fs::path png = dir_ / name;
    EXPECT_EQ(fluxel("render " + quoted(store_) + " " + args + " -o " + quoted(png), &out), 0)
        << out;
    return bytesOf(png);
  };
  const std::string automatic = render("--width 100 --height 90", "auto.png");
  EXPECT_EQ(automatic, render("--width 100 --height 90 --level 1", "level1.png"));
  EXPECT_NE(automatic, render("--width 100 --height 90 --level 0", "level0.png"));
  EXPECT_EQ(render("--width 300 --height 200", "large.png"),
            render("--width 300 --height 200 --level 0", "large0.png"));
}

// Zoomed in 6 times under a memory limit whose quarter (3 MiB) does not
// hold all of level 0 (its 2 channels of 256 × 256 × 32 voxels): the
// render reads the part of level 0 in view, and draws what a render of all
// of level 0 draws.
TEST_F(PyramidDetail, AZoomedInRenderReadsThePartInViewAtItsPixelsLevel) {
  std::string out;
  // One look on every side (auto levels differ from level to level).
  std::string view = "--width 120 --height 120 --set camera.zoom=6 --set camera.pan_x=0.1";
  for (const char* c : {"0", "1"}) {
    for (const char* setting : {"range_min=10", "range_max=200", "luminance=3", "alpha=0.03"})
      view += std::string(" --set channel.") + c + "." + setting;
  }
  const fs::path part = dir_ / "part.png", whole = dir_ / "whole.png", coarse = dir_ / "coarse.png";
  ASSERT_EQ(
      fluxel("render " + quoted(store_) + " " + view + " --memory-limit 12M -o " + quoted(part),
             &out),
      0)
      << out;
  EXPECT_NE(out.find("s.ome.zarr: level 0, the part in view"), std::string::npos) << out;
  ASSERT_EQ(
      fluxel("render " + quoted(store_) + " " + view + " --level 0 -o " + quoted(whole), &out), 0)
      << out;
  ASSERT_EQ(
      fluxel("render " + quoted(store_) + " " + view + " --level 1 -o " + quoted(coarse), &out), 0)
      << out;
  const Image a = readPng(whole), b = readPng(part);
  const test::ImageDiff d = test::compareImages(a, b);
  EXPECT_TRUE(test::withinRenderTolerance(d))
      << "mean " << d.mean << ", p99 " << d.p99 << ", max " << d.max << " in "
      << test::writeFailureImages("pyramid_part_cli", a, b);
  EXPECT_GT(test::coverage(b), 0.1);
  // Level 1, which it was opened at for 120 pixels, looks otherwise.
  EXPECT_FALSE(test::withinRenderTolerance(test::compareImages(a, readPng(coarse))));
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

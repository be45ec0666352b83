// Files of several images through the command line: fluxel info lists their
// series and levels from the metadata; render opens the one --series names.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

namespace fs = std::filesystem;

std::string fluxel(const std::string& args, int* status) {
  std::string output;
  *status = test::runFluxel(args, test::emptyConfigDir(), &output);
  return output;
}

const fs::path kSeries = test::sharedData() / "formats/ome-zarr/fake-series-2.zarr";
const fs::path kPyramid = test::sharedData() / "formats/ome-zarr/5d_dataset_v5.ome.zarr";

TEST(SeriesCli, InfoListsEverySeriesOrTheOneAskedFor) {
  int status = -1;
  std::string out = fluxel("info " + test::shellQuote(kSeries.string()), &status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_NE(out.find("holds     2 series (open one with --series N)"), std::string::npos) << out;
  EXPECT_NE(out.find("series 0: series\n"), std::string::npos) << out;
  EXPECT_NE(out.find("series 1: series 2\n"), std::string::npos) << out;

  out = fluxel("info --json " + test::shellQuote(kSeries.string()), &status);
  ASSERT_EQ(status, 0) << out;
  nlohmann::json j = nlohmann::json::parse(out);
  EXPECT_EQ(j["reader"], "ome-zarr");
  EXPECT_EQ(j["series_count"], 2);
  ASSERT_EQ(j["series"].size(), 2u);
  EXPECT_EQ(j["series"][1]["size"], nlohmann::json({512, 512, 1}));
  EXPECT_EQ(j["series"][1]["levels"], nlohmann::json({{512, 512, 1}, {256, 256, 1}}));

  out = fluxel("info --json --series 1 " + test::shellQuote(kSeries.string()), &status);
  ASSERT_EQ(status, 0) << out;
  j = nlohmann::json::parse(out);
  ASSERT_EQ(j["series"].size(), 1u);
  EXPECT_EQ(j["series"][0]["series"], 1);
  EXPECT_EQ(j["series"][0]["name"], "series 2");

  out = fluxel("info --series 2 " + test::shellQuote(kSeries.string()), &status);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("fake-series-2.zarr"), std::string::npos) << out;
  EXPECT_NE(out.find("no series 2: it holds 2 series (0 \"series\", 1 \"series 2\")"),
            std::string::npos)
      << out;
}

TEST(SeriesCli, InfoGivesChannelsWindowsAndLevels) {
  int status = -1;
  const std::string out = fluxel("info --json " + test::shellQuote(kPyramid.string()), &status);
  ASSERT_EQ(status, 0) << out;
  const nlohmann::json s = nlohmann::json::parse(out)["series"][0];
  EXPECT_EQ(s["size"], nlohmann::json({64, 64, 16}));
  EXPECT_EQ(s["frames"], 4);
  EXPECT_EQ(s["channels"], 3);
  EXPECT_EQ(s["channel_info"][0]["name"], "lynEGFP");
  EXPECT_EQ(s["channel_info"][0]["display_range"], nlohmann::json({3.0, 246.0}));
  EXPECT_EQ(s["levels"], nlohmann::json({{64, 64, 16}, {32, 32, 8}}));
}

TEST(SeriesCli, RenderOpensTheSeriesAndLevelAsked) {
  const fs::path dir = test::scratchDir("series-cli-render");
  int status = -1;
  std::string out = fluxel("render " + test::shellQuote(kSeries.string()) +
                               " --series 1 --width 64 --height 64 -o " +
                               test::shellQuote((dir / "s1.png").string()),
                           &status);
  EXPECT_EQ(status, 0) << out;
  EXPECT_TRUE(fs::exists(dir / "s1.png"));
  out = fluxel("render " + test::shellQuote(kPyramid.string()) +
                   " --level 1 --width 64 --height 64 -o " +
                   test::shellQuote((dir / "l1.png").string()),
               &status);
  EXPECT_EQ(status, 0) << out;
  EXPECT_TRUE(fs::exists(dir / "l1.png"));

  out = fluxel("render " + test::shellQuote(kSeries.string()) + " --series 3 -o " +
                   test::shellQuote((dir / "none.png").string()),
               &status);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("no series 3"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "none.png"));

  const fs::path tiff = test::sharedData() / "imagej/spots_2ch.tif";
  out = fluxel("render " + test::shellQuote(tiff.string()) + " --series 1 -o " +
                   test::shellQuote((dir / "tiff.png").string()),
               &status);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("holds one image"), std::string::npos) << out;
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

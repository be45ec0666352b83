// A cut file through the command line: the error says where the file ends
// and that --salvage opens what is readable; with it, info describes the
// readable part and its note.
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

fs::path fixture(const std::string& name) {
  return test::pythonFixture("truncated", "tests/fixtures/make_truncated.py") / name;
}

TEST(TruncatedCli, InfoRefusesACutFileAndSaysHowToOpenIt) {
  int status = -1;
  const std::string out = fluxel("info " + test::shellQuote(fixture("ij_third.tif")), &status);
  EXPECT_EQ(status, 1) << out;
  EXPECT_NE(out.find("ij_third.tif: page 2 at offset 168384 lies past the end of the file (57400 "
                     "bytes) (--salvage opens what is readable)"),
            std::string::npos)
      << out;
}

TEST(TruncatedCli, InfoSalvagePrintsTheReadablePartAndItsNote) {
  int status = -1;
  std::string out =
      fluxel("info --salvage " + test::shellQuote(fixture("ome_strip.ome.tif")), &status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_NE(out.find("  size      70 × 50 × 4\n"), std::string::npos) << out;
  EXPECT_NE(out.find("  frames    1\n"), std::string::npos) << out;
  EXPECT_NE(out.find("  note      salvaged: 8 of 24 planes (time point 1 of 3); the pixel data of "
                     "page 13"),
            std::string::npos)
      << out;

  out = fluxel("info --salvage --json " + test::shellQuote(fixture("third.nrrd")), &status);
  ASSERT_EQ(status, 0) << out;
  const nlohmann::json j = nlohmann::json::parse(out);
  EXPECT_EQ(j["frames"], 1);
  ASSERT_EQ(j["notes"].size(), 1u) << out;
  EXPECT_EQ(
      j["notes"][0].get<std::string>().rfind("salvaged: 8 of 24 planes (time point 1 of 3)", 0), 0u)
      << out;

  // A whole file has no note, with --salvage or without.
  out = fluxel("info --salvage --json " + test::shellQuote(fixture("whole.nrrd")), &status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_EQ(nlohmann::json::parse(out)["notes"], nlohmann::json::array()) << out;
}

TEST(TruncatedCli, RenderSalvageDrawsTheReadablePartAndSaysWhatIsLeftOut) {
  const fs::path png = test::scratchDir("truncated-cli") / "out.png";
  int status = -1;
  std::string out = fluxel("render " + test::shellQuote(fixture("ij_strip.tif")) +
                               " --width 64 --height 64 -o " + test::shellQuote(png.string()),
                           &status);
  EXPECT_EQ(status, 1) << out;
  EXPECT_NE(out.find("(--salvage opens what is readable)"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(png));

  out = fluxel("render --salvage " + test::shellQuote(fixture("ij_strip.tif")) +
                   " --width 64 --height 64 -o " + test::shellQuote(png.string()),
               &status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_TRUE(fs::exists(png));
  EXPECT_NE(out.find("salvaged: 6 of 24 planes (z planes 1–3 of 4 of time point 1 of 3)"),
            std::string::npos)
      << out;
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

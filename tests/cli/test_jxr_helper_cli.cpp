// JPEG-XR subblocks are decoded by the helper program fluxel-jxr
// (io/czi/JxrDecode.h): the command line finds the one this build made, and
// says so when the helper it is pointed at is missing.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

namespace fs = std::filesystem;

// fluxel with `environment` (VAR=VALUE …) set, its status and its output.
int runWith(const std::string& environment, const std::string& args, std::string* output) {
  return test::runCommand("env -u DISPLAY -u WAYLAND_DISPLAY XDG_CONFIG_HOME=" +
                              test::shellQuote(test::emptyConfigDir().string()) + " " +
                              environment + " " + test::shellQuote(test::fluxelBinary().string()) +
                              " " + args,
                          output);
}

// Renders the synthetic JPEG-XR CZI to `png` with `environment` set.
int renderJpegXr(const std::string& environment, const fs::path& png, std::string* output) {
  const fs::path file =
      test::pythonFixture("czi_synthetic", "tests/fixtures/czi_make_fixtures.py") /
      "jxr_gray16.czi";
  return runWith(environment,
                 "render " + test::shellQuote(file.string()) + " --width 32 --height 32 -o " +
                     test::shellQuote(png.string()),
                 output);
}

TEST(JpegXrHelperCli, RendersThroughTheHelper) {
  const fs::path png = test::scratchDir("jxr_helper_cli") / "found.png";
  std::string out;
  EXPECT_EQ(renderJpegXr("", png, &out), 0) << out;
  EXPECT_TRUE(fs::is_regular_file(png)) << out;
}

TEST(JpegXrHelperCli, AMissingHelperIsNamed) {
  const fs::path png = test::scratchDir("jxr_helper_cli") / "missing.png";
  std::string out;
  EXPECT_EQ(renderJpegXr("FLUXEL_JXR_HELPER=/nonexistent/fluxel-jxr", png, &out), 1) << out;
  EXPECT_NE(out.find("jxr_gray16.czi"), std::string::npos) << out;
  EXPECT_NE(out.find("could not start the JPEG-XR helper /nonexistent/fluxel-jxr"),
            std::string::npos)
      << out;
  EXPECT_FALSE(fs::exists(png));
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

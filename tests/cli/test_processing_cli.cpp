// `fluxel process`, `fluxel histogram` and `fluxel bench median` through the
// front door, with scipy and numpy reading what they wrote.
#include <gtest/gtest.h>

#include <fstream>
#include <numeric>
#include <string>

#include <nlohmann/json.hpp>

#include "io/PngFile.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

std::string fluxel(const std::string& args, int* status) {
  std::string output;
  *status = test::runCommand(test::shellQuote(test::fluxelBinary().string()) + " " + args, &output);
  return output;
}

// Runs a Python script with arguments; returns its output, fails on error.
std::string python(const std::filesystem::path& dir, const std::string& script,
                   const std::string& args) {
  std::ofstream(dir / "script.py") << script;
  std::string out;
  const int status = test::runCommand(
      test::python() + " " + test::shellQuote((dir / "script.py").string()) + " " + args, &out);
  EXPECT_EQ(status, 0) << out;
  return out;
}

// Random two-channel stacks of each type written by tifffile; fluxel filters
// them and scipy.ndimage.median_filter(mode="nearest") says what the
// filtered channel must hold, voxel for voxel; the other channel is a copy.
TEST(ProcessCli, MedianMatchesScipyAndCopiesTheOtherChannels) {
  const auto dir = test::scratchDir("cli-process");
  const std::string write =
      "import sys, numpy as np, tifffile\n"
      "rng = np.random.default_rng(11)\n"
      "for name, dtype in [('u8', np.uint8), ('u16', np.uint16), ('f32', np.float32)]:\n"
      "    if dtype == np.float32:\n"
      "        d = rng.normal(0, 100, (9, 2, 23, 37)).astype(dtype)\n"
      "    else:\n"
      "        d = rng.integers(0, np.iinfo(dtype).max, (9, 2, 23, 37), endpoint=True, "
      "dtype=dtype)\n"
      "    tifffile.imwrite(sys.argv[1] + '/' + name + '.tif', d, imagej=True,\n"
      "                     metadata={'axes': 'ZCYX', 'spacing': 2.0, 'unit': 'um'})\n";
  python(dir, write, test::shellQuote(dir.string()));

  struct Case {
    std::string name, args;
    int size, zRadius;
    bool onlyChannel1;
  };
  for (const Case& c : {Case{"u8", "--median 3", 3, 1, false},
                        Case{"u16", "--median 5 --z-radius 1 --channel 1", 5, 1, true},
                        Case{"f32", "--median 3 --z-radius 0 --channel 1", 3, 0, true}}) {
    SCOPED_TRACE(c.name);
    const std::string in = (dir / (c.name + ".tif")).string();
    const std::string out = (dir / (c.name + "-median.tif")).string();
    int status = -1;
    const std::string said = fluxel(
        "process " + test::shellQuote(in) + " -o " + test::shellQuote(out) + " " + c.args, &status);
    ASSERT_EQ(status, 0) << said;
    EXPECT_NE(said.find("wrote"), std::string::npos) << said;
    const std::string check =
        "import sys, numpy as np, tifffile\n"
        "from scipy.ndimage import median_filter\n"
        "a = tifffile.imread(sys.argv[1]); b = tifffile.imread(sys.argv[2])\n"
        "size, rz, only1 = int(sys.argv[3]), int(sys.argv[4]), sys.argv[5] == '1'\n"
        "assert a.shape == b.shape and a.dtype == b.dtype, (a.shape, b.shape, b.dtype)\n"
        "for c in range(a.shape[1]):\n"
        "    if only1 and c == 0:\n"
        "        want = a[:, c]\n"
        "    else:\n"
        "        want = median_filter(a[:, c], size=(2 * rz + 1, size, size), mode='nearest')\n"
        "    assert np.array_equal(b[:, c], want), ('channel', c, int((b[:, c] != want).sum()))\n"
        "m = tifffile.TiffFile(sys.argv[2]).imagej_metadata\n"
        "print('ok', m['spacing'], m['channels'])\n";
    EXPECT_EQ(
        python(dir, check,
               test::shellQuote(in) + " " + test::shellQuote(out) + " " + std::to_string(c.size) +
                   " " + std::to_string(c.zRadius) + " " + (c.onlyChannel1 ? "1" : "0")),
        "ok 2.0 2\n");
  }
}

TEST(ProcessCli, RefusesBadOptionsAndTheInputAsOutput) {
  const auto dir = test::scratchDir("cli-process-bad");
  const std::string file = (dir / "s.tif").string();
  int status = -1;
  fluxel("sample " + test::shellQuote(file) + " --size 16,16,4 --channels 2", &status);
  ASSERT_EQ(status, 0);
  const std::string q = test::shellQuote(file);
  std::string out = fluxel("process " + q + " -o " + q + " --median 3", &status);
  EXPECT_EQ(status, 1);
  EXPECT_NE(out.find("input"), std::string::npos) << out;
  fluxel("process " + q + " -o " + test::shellQuote((dir / "o.tif").string()) + " --median 4",
         &status);
  EXPECT_NE(status, 0);
  out = fluxel("process " + q + " -o " + test::shellQuote((dir / "o.tif").string()) +
                   " --median 3 --channel 2",
               &status);
  EXPECT_EQ(status, 1);
  EXPECT_NE(out.find("channel 2"), std::string::npos) << out;
  EXPECT_FALSE(std::filesystem::exists(dir / "o.tif"));
}

TEST(HistogramCli, JsonHasBothHistogramsAndLevels) {
  const auto dir = test::scratchDir("cli-histogram");
  const std::string file = (dir / "s.tif").string();
  int status = -1;
  fluxel("sample " + test::shellQuote(file) + " --size 64,48,12 --channels 2", &status);
  ASSERT_EQ(status, 0);
  const std::string out = fluxel("histogram --json " + test::shellQuote(file), &status);
  ASSERT_EQ(status, 0) << out.substr(0, 500);
  const auto j = nlohmann::json::parse(out);
  ASSERT_EQ(j["channels"].size(), 2u);
  for (const auto& c : j["channels"]) {
    EXPECT_EQ(c["type"], "uint8");
    EXPECT_EQ(c["voxels"], 64 * 48 * 12);
    const auto counts = c["counts"].get<std::vector<std::uint64_t>>();
    ASSERT_EQ(counts.size(), 256u);
    EXPECT_EQ(std::accumulate(counts.begin(), counts.end(), std::uint64_t{0}), 64u * 48 * 12);
    EXPECT_EQ(c["intensity_edges"].size(), 257u);
    EXPECT_EQ(c["gradient_edges"].size(), 257u);
    const auto joint = c["joint"].get<std::vector<std::vector<std::uint64_t>>>();
    ASSERT_EQ(joint.size(), 256u);
    std::uint64_t total = 0;
    for (std::size_t i = 0; i < 256; ++i) {
      ASSERT_EQ(joint[i].size(), 256u);
      const std::uint64_t row = std::accumulate(joint[i].begin(), joint[i].end(), std::uint64_t{0});
      EXPECT_EQ(row, counts[i]) << "intensity bin " << i;
      total += row;
    }
    EXPECT_EQ(total, 64u * 48 * 12);
    EXPECT_LT(c["levels"]["low"].get<double>(), c["levels"]["high"].get<double>());
    EXPECT_GT(c["gradient_factor"].get<double>(), 0.0);
  }
  const auto one = nlohmann::json::parse(
      fluxel("histogram --json --channel 1 " + test::shellQuote(file), &status));
  ASSERT_EQ(one["channels"].size(), 1u);
  EXPECT_EQ(one["channels"][0]["channel"], 1);
  EXPECT_EQ(one["channels"][0]["joint"], j["channels"][1]["joint"]);
  fluxel("histogram --channel 2 " + test::shellQuote(file), &status);
  EXPECT_EQ(status, 1);
}

TEST(HistogramCli, PngShowsOnePanelAChannel) {
  const auto dir = test::scratchDir("cli-histogram-png");
  const std::string file = (dir / "s.tif").string();
  int status = -1;
  fluxel("sample " + test::shellQuote(file) + " --size 48,48,10 --channels 3", &status);
  ASSERT_EQ(status, 0);
  const std::string png = (dir / "h.png").string();
  const std::string out =
      fluxel("histogram " + test::shellQuote(file) + " -o " + test::shellQuote(png), &status);
  ASSERT_EQ(status, 0) << out;
  const Image image = readPng(png);
  EXPECT_EQ(image.height, 256u);
  EXPECT_EQ(image.width, 3u * 256 + 2 * 4);
  // The darkest, flattest voxels (low intensity, low gradient: the bottom
  // left) are the most numerous: the brightest pixel of each panel.
  for (std::size_t k = 0; k < 3; ++k) {
    int lit = 0;
    for (std::size_t y = 0; y < 256; ++y) {
      for (std::size_t x = 0; x < 256; ++x) {
        const std::uint8_t* p = image.pixel(k * 260 + x, y);
        if (p[0] + p[1] + p[2] > 0)
          ++lit;
      }
    }
    EXPECT_GT(lit, 50) << "panel " << k;
  }
}

TEST(BenchCli, MedianPrintsItsTiming) {
  const auto dir = test::scratchDir("cli-bench-median");
  const std::string file = (dir / "s.tif").string();
  int status = -1;
  fluxel("sample " + test::shellQuote(file) + " --size 64,64,16 --channels 2", &status);
  ASSERT_EQ(status, 0);
  const std::string out = fluxel(
      "bench median " + test::shellQuote(file) + " --threads 1 --runs 2 --channel 1", &status);
  ASSERT_EQ(status, 0) << out;
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j["benchmark"], "median");
  EXPECT_EQ(j["threads"], 1);
  EXPECT_EQ(j["channel"], 1);
  EXPECT_EQ(j["window"], "3x3x3");
  EXPECT_GT(j["median_ms"].get<double>(), 0.0);
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

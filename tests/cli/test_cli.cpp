// The fluxel command through its front door: what a user or a script sees.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "io/ReaderRegistry.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

std::string fluxel(const std::string& args, int* status = nullptr) {
  std::string output;
  const int s =
      test::runCommand(test::shellQuote(test::fluxelBinary().string()) + " " + args, &output);
  if (status)
    *status = s;
  return output;
}

TEST(Cli, SampleWritesAnImageJHyperstackThatTifffileReads) {
  const auto dir = test::scratchDir("cli-sample");
  const std::string file = (dir / "sample.tif").string();
  int status = -1;
  const std::string out = fluxel(
      "sample " + test::shellQuote(file) + " --size 64,48,20 --channels 3 --seed 7", &status);
  ASSERT_EQ(status, 0) << out;

  // Another tool sees the same hyperstack: channels, slices, spacing, unit.
  const std::string check =
      "import sys, tifffile\n"
      "t = tifffile.TiffFile(sys.argv[1])\n"
      "m = t.imagej_metadata\n"
      "d = t.asarray()\n"
      "x = t.pages[0].tags['XResolution'].value\n"
      "print(d.shape, d.dtype, m['channels'], m['slices'], m['spacing'], m['unit'], "
      "round(x[1] / x[0], 4), int(d.max()) > 0)\n";
  std::ofstream(dir / "check.py") << check;
  std::string seen;
  ASSERT_EQ(test::runCommand(test::python() + " " + test::shellQuote((dir / "check.py").string()) +
                                 " " + test::shellQuote(file),
                             &seen),
            0)
      << seen;
  EXPECT_EQ(seen, "(20, 3, 48, 64) uint8 3 20 2.0 micron 0.5 True\n");
}

// At 16 bits as NRRD files, one per channel: the 8-bit sample's voxels ×
// 257, with its spacing, as another reader (teem's, through fluxel's NRRD
// reader) sees them.
TEST(Cli, SampleWritesSixteenBitNrrdChannels) {
  const auto dir = test::scratchDir("cli-sample-16");
  int status = -1;
  const std::string tif = (dir / "s.tif").string();
  std::string out =
      fluxel("sample " + test::shellQuote(tif) + " --size 40,30,8 --channels 2", &status);
  ASSERT_EQ(status, 0) << out;
  out = fluxel("sample " + test::shellQuote((dir / "wide.nrrd").string()) +
                   " --size 40,30,8 --channels 2 --bits 16",
               &status);
  ASSERT_EQ(status, 0) << out;
  const Dataset narrow = openDataset(tif);
  for (std::size_t c = 0; c < 2; ++c) {
    const auto file = dir / ("wide-c" + std::to_string(c) + ".nrrd");
    ASSERT_TRUE(std::filesystem::exists(file)) << out;
    const Dataset wide = openDataset(file);
    ASSERT_EQ(wide.type(), VoxelType::UInt16);
    const auto a = narrow.volume(c).voxels<std::uint8_t>();
    const auto b = wide.volume(0).voxels<std::uint16_t>();
    ASSERT_EQ(a.size(), b.size());
    std::size_t wrong = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
      wrong += b[i] == a[i] * 257u ? 0 : 1;
    EXPECT_EQ(wrong, 0u);
    EXPECT_NEAR(wide.volume(0).spacing().z, 2.0, 1e-9);
  }
  EXPECT_NE(fluxel("sample " + test::shellQuote(tif) + " --bits 12", &status).find("bits"),
            std::string::npos);
  EXPECT_NE(status, 0);
}

TEST(Cli, InfoJsonHasTheDocumentedKeys) {
  const auto dir = test::scratchDir("cli-info");
  const std::string file = (dir / "sample.tif").string();
  int status = -1;
  fluxel("sample " + test::shellQuote(file) + " --size 32,30,10 --channels 2", &status);
  ASSERT_EQ(status, 0);
  const std::string out = fluxel("info --json " + test::shellQuote(file), &status);
  ASSERT_EQ(status, 0) << out;
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j["size"], nlohmann::json({32, 30, 10}));
  EXPECT_EQ(j["channels"], 2);
  EXPECT_EQ(j["frames"], 1);
  EXPECT_EQ(j["type"], "uint8");
  EXPECT_EQ(j["spacing"], nlohmann::json({0.5, 0.5, 2.0}));
  EXPECT_EQ(j["unit"], "µm");
  EXPECT_EQ(j["reader"], "tiff/imagej");
}

TEST(Cli, InfoOnRealDataAndWithASpacingOverride) {
  int status = -1;
  const auto planes = test::sharedData() / "planes/cellfinder_crop";
  const std::string out =
      fluxel("info --json --spacing 2,2,5 --unit µm " + test::shellQuote(planes.string()), &status);
  ASSERT_EQ(status, 0) << out;
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j["size"], nlohmann::json({667, 510, 30}));
  EXPECT_EQ(j["channels"], 2);
  EXPECT_EQ(j["type"], "uint16");
  EXPECT_EQ(j["spacing"], nlohmann::json({2.0, 2.0, 5.0}));
}

TEST(Cli, SeveralFilesGiveAnArrayOrOneDatasetOfChannels) {
  const auto data = test::sharedData() / "imagej";
  const std::string a = test::shellQuote((data / "spots_2ch.tif").string());
  int status = -1;
  auto j = nlohmann::json::parse(fluxel("info --json " + a + " " + a, &status));
  ASSERT_EQ(status, 0);
  ASSERT_TRUE(j.is_array());
  EXPECT_EQ(j.size(), 2u);
  j = nlohmann::json::parse(fluxel("info --json --files-are-channels " + a + " " + a, &status));
  ASSERT_EQ(status, 0);
  EXPECT_EQ(j["channels"], 4);
}

TEST(Cli, BadInputFailsWithAMessageNamingTheFile) {
  const auto dir = test::scratchDir("cli-bad");
  std::ofstream(dir / "broken.tif") << "not a tiff";
  int status = 0;
  const std::string out =
      fluxel("info " + test::shellQuote((dir / "broken.tif").string()), &status);
  EXPECT_EQ(status, 1);
  EXPECT_NE(out.find("broken.tif"), std::string::npos) << out;
  EXPECT_NE(out.find("none that Fluxel reads"), std::string::npos) << out;
  // A mesh opened as a volume, or a vendor file, is named for what it is,
  // with what to do.
  const std::string mesh = fluxel(
      "render " + test::shellQuote((test::sharedData() / "meshes/fly_DA1_neuron.ply").string()) +
          " -o " + test::shellQuote((dir / "mesh.png").string()),
      &status);
  EXPECT_EQ(status, 1);
  EXPECT_NE(mesh.find("fly_DA1_neuron.ply"), std::string::npos) << mesh;
  EXPECT_NE(mesh.find("PLY mesh"), std::string::npos) << mesh;
  EXPECT_NE(mesh.find("not a volume"), std::string::npos) << mesh;
  EXPECT_NE(mesh.find("--mesh"), std::string::npos) << mesh;
  const std::string surf = fluxel(
      "render " + test::shellQuote((test::sharedData() / "meshes/tetrahedron.surf").string()) +
          " -o " + test::shellQuote((dir / "surf.png").string()),
      &status);
  EXPECT_NE(surf.find("Amira HyperSurface mesh"), std::string::npos) << surf;
  // A vendor file of a kind this version does not read, and one that is
  // named as a kind it reads but is not.
  std::ofstream(dir / "scan.oib") << "Olympus";
  const std::string oib = fluxel("info " + test::shellQuote((dir / "scan.oib").string()), &status);
  EXPECT_EQ(status, 1);
  EXPECT_NE(oib.find("Olympus FluoView file"), std::string::npos) << oib;
  EXPECT_NE(oib.find("OME-TIFF"), std::string::npos) << oib;
  std::ofstream(dir / "fake.czi") << "not a zeiss file";
  const std::string czi = fluxel("info " + test::shellQuote((dir / "fake.czi").string()), &status);
  EXPECT_EQ(status, 1);
  EXPECT_NE(czi.find("fake.czi"), std::string::npos) << czi;
  EXPECT_NE(czi.find("does not start as a Zeiss CZI file does"), std::string::npos) << czi;
  fluxel("sample " + test::shellQuote((dir / "x.tif").string()) + " --size 0,1,1", &status);
  EXPECT_NE(status, 0);
}

TEST(Cli, BenchLoadPrintsTheMedian) {
  const auto dir = test::scratchDir("cli-bench");
  const std::string file = (dir / "s.tif").string();
  int status = -1;
  fluxel("sample " + test::shellQuote(file) + " --size 32,32,8", &status);
  ASSERT_EQ(status, 0);
  const auto j =
      nlohmann::json::parse(fluxel("bench load " + test::shellQuote(file) + " --runs 3", &status));
  ASSERT_EQ(status, 0);
  EXPECT_EQ(j["runs"], 3);
  EXPECT_EQ(j["bytes"], 32 * 32 * 8 * 3);
  EXPECT_GT(j["median_ms"].get<double>(), 0.0);
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

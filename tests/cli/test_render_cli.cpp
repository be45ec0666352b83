// `fluxel render` and `fluxel settings` through the front door.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "core/SettingsSchema.h"
#include "io/PngFile.h"
#include "io/ReaderRegistry.h"
#include "render/RenderEngine.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

std::string fluxel(const std::string& args, int* status) {
  std::string output;
  // No display: the renderer must not need one. No user defaults either:
  // the pictures must not depend on who runs the tests.
  const auto config = test::emptyConfigDir();
  *status = test::runCommand(
      "env -u DISPLAY -u WAYLAND_DISPLAY XDG_CONFIG_HOME=" + test::shellQuote(config.string()) +
          " " + test::shellQuote(test::fluxelBinary().string()) + " " + args,
      &output);
  return output;
}

class RenderCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // Keyed by the binary's time stamp: a rebuilt generator makes a new sample.
    const std::string key = std::to_string(
        std::filesystem::last_write_time(test::fluxelBinary()).time_since_epoch().count());
    dir_ = test::sharedFixture("cli-render", key, [](const std::filesystem::path& out) {
      int status = -1;
      const std::string log = fluxel(
          "sample " + test::shellQuote((out / "s.tif").string()) + " --size 64,60,24", &status);
      EXPECT_EQ(status, 0) << log;
      return status == 0;
    });
  }
  // Each test writes its pictures into its own folder.
  static std::string png(const std::string& name) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const auto dir = dir_.parent_path() / (std::string("cli-render-") + info->name());
    std::filesystem::create_directories(dir);
    return (dir / name).string();
  }
  static std::string sample() { return test::shellQuote((dir_ / "s.tif").string()); }
  static std::filesystem::path dir_;
};
std::filesystem::path RenderCli::dir_;

TEST_F(RenderCli, RendersASensibleDefaultPictureWithoutADisplay) {
  int status = -1;
  const std::string out = fluxel(
      "render " + sample() + " -o " + png("default.png") + " --width 96 --height 80", &status);
  ASSERT_EQ(status, 0) << out;
  const Image image = readPng(png("default.png"));
  EXPECT_EQ(image.width, 96u);
  EXPECT_EQ(image.height, 80u);
  // Something shows (a sample is mostly dark background, and its dense
  // channel starts transparent), and not everything is saturated.
  EXPECT_GT(test::meanBrightness(image), 0.5);
  EXPECT_LT(test::meanBrightness(image), 200.0);
  int brightest = 0;
  for (std::size_t i = 0; i < image.rgba.size(); ++i) {
    if (i % 4 != 3)
      brightest = std::max(brightest, int(image.rgba[i]));
  }
  EXPECT_GT(brightest, 40);
}

TEST_F(RenderCli, EveryModeAndOptionIsAccepted) {
  const char* variants[] = {"--mode layered",
                            "--mode composite",
                            "--mode depth",
                            "--mip",
                            "--projection ortho --view +x",
                            "--view -y",
                            "--background 0.2,0.2,0.2",
                            "--set channel.1.visible=false --set alpha=0.2 --set camera.zoom=1.5"};
  for (const char* v : variants) {
    int status = -1;
    const std::string out = fluxel(
        "render " + sample() + " -o " + png("v.png") + " --width 48 --height 48 " + v, &status);
    EXPECT_EQ(status, 0) << v << ": " << out;
  }
}

TEST_F(RenderCli, SetChangesThePictureAndBadKeysAreRefused) {
  int status = -1;
  // (Defaults are auto-exposed: compare two explicit luminances.)
  fluxel("render " + sample() + " -o " + png("a.png") + " --width 48 --height 48 --set luminance=1",
         &status);
  ASSERT_EQ(status, 0);
  fluxel("render " + sample() + " -o " + png("b.png") + " --width 48 --height 48 --set luminance=3",
         &status);
  ASSERT_EQ(status, 0);
  EXPECT_GT(test::meanBrightness(readPng(png("b.png"))),
            test::meanBrightness(readPng(png("a.png"))) * 1.3);

  std::string out =
      fluxel("render " + sample() + " -o " + png("c.png") + " --set no_such=1", &status);
  EXPECT_EQ(status, 1);
  EXPECT_NE(out.find("no_such"), std::string::npos) << out;
  out = fluxel("render " + sample() + " -o " + png("c.png") + " --set alpha=7", &status);
  EXPECT_EQ(status, 1);
  EXPECT_NE(out.find("outside"), std::string::npos) << out;
  out =
      fluxel("render " + sample() + " -o " + png("c.png") + " --set channel.9.alpha=0.5", &status);
  EXPECT_EQ(status, 1);
}

TEST_F(RenderCli, EveryRendererGivesThePictureOfTheReference) {
  int status = -1;
  fluxel("render " + sample() + " -o " + png("reference.png") +
             " --width 40 --height 40 --renderer reference",
         &status);
  ASSERT_EQ(status, 0);
  const Image reference = readPng(png("reference.png"));
  for (const char* renderer : {"gl", "cpu", "auto"}) {
    const std::string out = png(std::string(renderer) + ".png");
    fluxel("render " + sample() + " -o " + out + " --width 40 --height 40 --renderer " + renderer,
           &status);
    ASSERT_EQ(status, 0) << renderer;
    const Image b = readPng(out);
    double diff = 0;
    for (std::size_t i = 0; i < reference.rgba.size(); ++i)
      diff += std::abs(int(reference.rgba[i]) - int(b.rgba[i]));
    EXPECT_LT(diff / static_cast<double>(reference.rgba.size()), 2.0) << renderer;
  }
  const std::string out =
      fluxel("render " + sample() + " -o " + png("x.png") + " --renderer vulkan", &status);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("vulkan"), std::string::npos) << out;
}

// On a software rasterizer (llvmpipe here) auto draws with the CPU ray
// caster; the benchmark says which renderer it timed.
// Meshes and shapes through the command line: drawn, set per mesh, saved
// in a project that renders the same picture; mistakes named.
TEST_F(RenderCli, MeshesAndShapesAreDrawnSetAndSaved) {
  int status = -1;
  const std::string surf =
      test::shellQuote((test::sharedData() / "meshes/tetrahedron.surf").string());
  const std::string size = " --width 96 --height 80 --renderer cpu";
  std::string out = fluxel("render " + sample() + " -o " + png("plain.png") + size, &status);
  ASSERT_EQ(status, 0) << out;
  // The tetrahedron is 2 µm across: scaled to fill part of the 32 µm sample.
  const std::string meshes = " --mesh " + surf +
                             " --shape 'box centre=8,8,10 size=6,6,6 rotate=0,0,30'"
                             " --set mesh.0.scale=6,6,6 mesh.0.translate=20,15,12"
                             " mesh.1.color=0,0,1 mesh.opacity=0.8 peel_layers=2";
  out = fluxel("render " + sample() + " -o " + png("meshes.png") + size + meshes +
                   " --save-project " + test::shellQuote(png("meshes.fluxel")),
               &status);
  ASSERT_EQ(status, 0) << out;
  const Image plain = readPng(png("plain.png")), withMeshes = readPng(png("meshes.png"));
  std::size_t red = 0, blue = 0;
  for (std::size_t i = 0; i < plain.rgba.size(); i += 4) {
    const int dr = withMeshes.rgba[i] - plain.rgba[i],
              db = withMeshes.rgba[i + 2] - plain.rgba[i + 2];
    red += dr > 60 && db < 30 ? 1 : 0;   // the tetrahedron's material is red
    blue += db > 60 && dr < 30 ? 1 : 0;  // the box was set blue
  }
  EXPECT_GT(red, 30u);
  EXPECT_GT(blue, 30u);
  // The project keeps them: the same picture again.
  out =
      fluxel("render " + test::shellQuote(png("meshes.fluxel")) + " -o " + png("again.png") + size,
             &status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_EQ(readPng(png("again.png")).rgba, withMeshes.rgba);

  out = fluxel("render " + sample() + " -o " + png("x.png") + " --mesh " + surf +
                   " --set mesh.3.color=1,0,0",
               &status);
  EXPECT_EQ(status, 1);
  EXPECT_NE(out.find("there are 1 meshes"), std::string::npos) << out;
  out = fluxel("render " + sample() + " -o " + png("x.png") + " --shape 'sphere size=3,3,3'",
               &status);
  EXPECT_EQ(status, 1);
  EXPECT_NE(out.find("box, ellipsoid or cylinder"), std::string::npos) << out;
  out = fluxel("render " + sample() + " -o " + png("x.png") + " --mesh " +
                   test::shellQuote((test::sharedData() / "meshes/malformed_labels.surf").string()),
               &status);
  EXPECT_EQ(status, 1);
  EXPECT_NE(out.find("malformed_labels.surf"), std::string::npos) << out;
}

TEST_F(RenderCli, CullingAndRegionsFromTheCommandLine) {
  int status = -1;
  const std::string size = " --width 96 --height 80 --renderer cpu";
  // The sample is 32 × 30 × 48 µm: a ball over its centre.
  const std::string ball =
      " --shape 'ellipsoid centre=16,15,24 size=16,16,24' --region mesh:0"
      " --set mesh.0.visible=false";
  std::string out = fluxel("render " + sample() + " -o " + png("plain.png") + size, &status);
  ASSERT_EQ(status, 0) << out;
  out = fluxel("render " + sample() + " -o " + png("culled.png") + size + ball +
                   " --set cull=inside --save-project " + test::shellQuote(png("culled.fluxel")),
               &status);
  ASSERT_EQ(status, 0) << out;
  const Image plain = readPng(png("plain.png")), culled = readPng(png("culled.png"));
  EXPECT_NE(plain.rgba, culled.rgba);
  // The project keeps the region and the culling: the same picture again.
  out =
      fluxel("render " + test::shellQuote(png("culled.fluxel")) + " -o " + png("again.png") + size,
             &status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_EQ(readPng(png("again.png")).rgba, culled.rgba);

  // The regions as labels and a culled channel, read back.
  out = fluxel("regions " + test::shellQuote(png("culled.fluxel")) + " --labels-out " +
                   png("labels.tif") + " --culled 1 --culled-out " + png("culled1.nrrd"),
               &status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_NE(out.find("region 0"), std::string::npos) << out;
  const Dataset labels = openDataset(png("labels.tif"));
  const Dataset data = openDataset((dir_ / "s.tif").string());
  const Dataset cut = openDataset(png("culled1.nrrd"));
  ASSERT_EQ(labels.extent(), data.extent());
  ASSERT_EQ(labels.type(), VoxelType::UInt8);
  const Volume& l = labels.volume(0);
  std::size_t inside = 0;
  for (std::size_t z = 0; z < l.extent().z; ++z) {
    for (std::size_t y = 0; y < l.extent().y; ++y) {
      for (std::size_t x = 0; x < l.extent().x; ++x) {
        const bool in = l.valueAt(x, y, z) == 1;
        inside += in ? 1 : 0;
        ASSERT_EQ(cut.volume(0).valueAt(x, y, z), in ? 0.0 : data.volume(1).valueAt(x, y, z));
      }
    }
  }
  // Volume of the ball: 4/3 π · 8 · 8 · 12 µm³ over 0.5 · 0.5 · 2 µm³ voxels.
  EXPECT_NEAR(static_cast<double>(inside), 4.0 / 3.0 * 3.14159265 * 8 * 8 * 12 / 0.5, 120.0);
  EXPECT_NE(out.find(std::to_string(inside) + " voxels"), std::string::npos) << out;

  // Mistakes name what is wrong.
  out =
      fluxel("render " + sample() + " -o " + png("x.png") + " --set channel.0.region.2.color=1,0,0",
             &status);
  EXPECT_EQ(status, 1);
  EXPECT_NE(out.find("0 regions"), std::string::npos) << out;
  out = fluxel("render " + sample() + " -o " + png("x.png") + " --region mesh:3", &status);
  EXPECT_EQ(status, 1);
  EXPECT_NE(out.find("there are 0 meshes"), std::string::npos) << out;
  out = fluxel("render " + sample() + " -o " + png("x.png") + ball + " --set region.0.cull=inside",
               &status);
  EXPECT_EQ(status, 1);
  EXPECT_NE(out.find("culling is the channel's"), std::string::npos) << out;
}

// Label volumes written by tifffile (as Cellpose and Fiji write them) come
// in as regions and go out as the same labels.
TEST(RegionsCli, LabelVolumesRoundTrip) {
  const std::filesystem::path labels =
      test::pythonFixture("labels", "tests/fixtures/make_label_fixtures.py");
  const std::filesystem::path dir = test::scratchDir("cli-labels");
  int status = -1;
  std::string out = fluxel(
      "sample " + test::shellQuote((dir / "s.tif").string()) + " --size 40,36,16 --channels 2",
      &status);
  ASSERT_EQ(status, 0) << out;
  for (const char* name : {"cellpose16.tif", "imagej8.tif"}) {
    const std::string back = (dir / (std::string("back-") + name)).string();
    out = fluxel("regions " + test::shellQuote((dir / "s.tif").string()) + " --region " +
                     test::shellQuote((labels / name).string()) + " --labels-out " +
                     test::shellQuote(back),
                 &status);
    ASSERT_EQ(status, 0) << out;
    // tifffile reads back exactly the labels it wrote.
    const std::string check =
        "import numpy, sys, tifffile\n"
        "a = tifffile.imread(sys.argv[1]); b = tifffile.imread(sys.argv[2])\n"
        "sys.exit(0 if a.shape == b.shape and (a.astype(numpy.uint32) == b).all() else 1)\n";
    const std::filesystem::path script = dir / "same.py";
    std::ofstream(script) << check;
    EXPECT_EQ(test::runCommand(test::python() + " " + test::shellQuote(script.string()) + " " +
                                   test::shellQuote((labels / name).string()) + " " +
                                   test::shellQuote(back),
                               &out),
              0)
        << name << ": " << out;
  }
  out = fluxel("regions " + test::shellQuote((dir / "s.tif").string()) + " --region " +
                   test::shellQuote((labels / "wrongsize.tif").string()) + " --labels-out " +
                   test::shellQuote((dir / "x.tif").string()),
               &status);
  EXPECT_EQ(status, 1);
  EXPECT_NE(out.find("wrongsize.tif"), std::string::npos) << out;
}

TEST_F(RenderCli, InfoDescribesAMesh) {
  int status = -1;
  const std::string out =
      fluxel("info --json " +
                 test::shellQuote((test::sharedData() / "meshes/nucleus_surface_vtk.obj").string()),
             &status);
  ASSERT_EQ(status, 0) << out;
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j["format"], "obj");
  EXPECT_EQ(j["parts"][0]["vertices"], 4430);
  EXPECT_EQ(j["parts"][0]["triangles"], 8856);
  EXPECT_EQ(j["parts"][0]["closed"], true);
  EXPECT_NEAR(j["parts"][0]["bounds"]["min"][0].get<double>(), 17.63, 0.01);
  EXPECT_NEAR(j["parts"][0]["bounds"]["max"][2].get<double>(), 13.76, 0.01);
}

TEST_F(RenderCli, BenchRenderNamesItsRenderer) {
  int status = -1;
  const std::string gl = fluxel(
      "bench render " + sample() + " --width 32 --height 32 --frames 1 --renderer gl", &status);
  ASSERT_EQ(status, 0) << gl;
  const auto json = nlohmann::json::parse(gl.substr(gl.find('{')));
  const std::string glName = json["renderer"];
  EXPECT_EQ(glName.rfind("gl: ", 0), 0u) << glName;
  const std::string autoOut = fluxel(
      "bench render " + sample() + " --width 32 --height 32 --frames 1 --threads 2", &status);
  ASSERT_EQ(status, 0) << autoOut;
  const std::string autoName = nlohmann::json::parse(autoOut.substr(autoOut.find('{')))["renderer"];
  EXPECT_EQ(autoName, isSoftwareRasterizer(glName) ? "cpu: 2 threads" : glName);
}

TEST(SettingsDocs, CliDocumentsEverySettingOfTheSchema) {
  std::ifstream in(test::sourceDir() / "docs/cli.md");
  std::stringstream text;
  text << in.rdbuf();
  for (const auto& s : viewSettingsSchema()) {
    EXPECT_NE(text.str().find("`" + std::string(s.key) + "`"), std::string::npos) << s.key;
  }
  for (const auto& s : channelSettingsSchema()) {
    EXPECT_NE(text.str().find("`" + std::string(s.key) + "`"), std::string::npos) << s.key;
  }
  // The table in the docs is exactly what the program prints.
  int status = -1;
  const std::string table = fluxel("settings --markdown", &status);
  ASSERT_EQ(status, 0);
  EXPECT_NE(text.str().find(table), std::string::npos)
      << "docs/cli.md is out of date: paste the output of `fluxel settings --markdown`";
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

// Meshes that assimp reads are read by the helper program fluxel-mesh
// (io/mesh/AssimpProtocol.h): the command line finds the one this build
// made, and a helper that is missing, crashes or answers nonsense is an
// error naming the mesh file, never the end of fluxel.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

namespace fs = std::filesystem;

class MeshHelperCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::scratchDir("mesh_helper_cli");
    std::string out;
    ASSERT_EQ(run("", "sample --size 24,24,8 " + quoted(dir_ / "s.tif"), &out), 0) << out;
    std::ofstream(dir_ / "tetra.obj") << "v 2 2 2\nv 20 2 2\nv 2 20 2\nv 2 2 6\n"
                                         "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
  }

  static std::string quoted(const fs::path& p) { return test::shellQuote(p.string()); }

  // fluxel with `environment` (VAR=VALUE …) set, its status and its output.
  static int run(const std::string& environment, const std::string& args, std::string* output) {
    return test::runCommand(
        "env -u DISPLAY -u WAYLAND_DISPLAY XDG_CONFIG_HOME=" + quoted(test::emptyConfigDir()) +
            " " + environment + " " + quoted(test::fluxelBinary()) + " " + args,
        output);
  }

  // Renders the sample with the mesh, through the helper `environment` names.
  int renderWithMesh(const std::string& environment, const fs::path& png, std::string* output) {
    return run(environment,
               "render " + quoted(dir_ / "s.tif") + " --mesh " + quoted(dir_ / "tetra.obj") +
                   " --width 32 --height 32 -o " + quoted(png),
               output);
  }

  // A stand-in helper: a shell script of `body`.
  fs::path script(const std::string& name, const std::string& body) {
    const fs::path path = dir_ / name;
    std::ofstream(path) << "#!/bin/sh\n" << body << "\n";
    fs::permissions(path, fs::perms::owner_all);
    return path;
  }

  fs::path dir_;
};

TEST_F(MeshHelperCli, RendersThroughTheHelper) {
  std::string out;
  EXPECT_EQ(renderWithMesh("", dir_ / "found.png", &out), 0) << out;
  EXPECT_TRUE(fs::is_regular_file(dir_ / "found.png")) << out;
}

TEST_F(MeshHelperCli, AMissingHelperIsNamed) {
  std::string out;
  EXPECT_EQ(renderWithMesh("FLUXEL_MESH_HELPER=/nonexistent/fluxel-mesh", dir_ / "m.png", &out), 1)
      << out;
  EXPECT_NE(out.find("tetra.obj"), std::string::npos) << out;
  EXPECT_NE(out.find("could not start the mesh helper /nonexistent/fluxel-mesh"), std::string::npos)
      << out;
  EXPECT_FALSE(fs::exists(dir_ / "m.png"));
}

// A helper that dies on the file (as assimp crashing would end it), and one
// that answers with bytes that are not the protocol.
TEST_F(MeshHelperCli, AHelperThatCrashesOrBabblesIsAnErrorNamingTheFile) {
  for (const std::string& body : {std::string("head -c 8 >/dev/null; kill -SEGV $$"),
                                  std::string("head -c 64 /dev/zero; sleep 1")}) {
    const fs::path helper = script("helper.sh", body);
    std::string out;
    EXPECT_EQ(renderWithMesh("FLUXEL_MESH_HELPER=" + quoted(helper), dir_ / "c.png", &out), 1)
        << body << "\n"
        << out;
    EXPECT_NE(
        out.find(
            "tetra.obj: the Wavefront OBJ content is damaged: the importer (assimp) crashed on it"),
        std::string::npos)
        << body << "\n"
        << out;
    EXPECT_FALSE(fs::exists(dir_ / "c.png"));
  }
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

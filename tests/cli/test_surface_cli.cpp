// `fluxel surface` and `fluxel bench surface` through the front door: a
// sphere stack written by tifffile gives the sphere's area and volume in µm,
// the NEUBIAS nucleus surface lands on its stack (the data interpolate to the
// threshold at every vertex), labels are smoothed and decimated closed, and
// bad requests say what is wrong.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <string>

#include <nlohmann/json.hpp>

#include "io/MeshReader.h"
#include "io/ReaderRegistry.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;

std::string fluxel(const std::string& args, int* status) {
  std::string output;
  *status = test::runCommand(test::shellQuote(test::fluxelBinary().string()) + " " + args, &output);
  return output;
}

// A uint8 sphere (radius 6 µm, centre (8.1, 7.9, 8.3) µm) at 128, rising 20 a
// µm inwards, and a uint16 label volume of two balls (labels 1 and 2), as
// ImageJ stacks of spacing 0.5, 0.5, 1 µm.
fs::path stacks() {
  static const std::string script =
      "import sys, numpy as np, tifffile\n"
      "z, y, x = np.mgrid[0:17, 0:33, 0:34]\n"
      "d = np.sqrt((x * 0.5 - 8.1) ** 2 + (y * 0.5 - 7.9) ** 2 + (z * 1.0 - 8.3) ** 2)\n"
      "v = np.clip(np.rint(128 + 20 * (6 - d)), 0, 255).astype(np.uint8)\n"
      "tifffile.imwrite(sys.argv[1] + '/sphere.tif', v, imagej=True, resolution=(2, 2),\n"
      "                 metadata={'axes': 'ZYX', 'spacing': 1.0, 'unit': 'um'})\n"
      "l = np.zeros((17, 33, 34), np.uint16)\n"
      "l[d <= 4] = 1\n"
      "d2 = np.sqrt((x * 0.5 - 12) ** 2 + (y * 0.5 - 8) ** 2 + (z * 1.0 - 8) ** 2)\n"
      "l[(d2 <= 3.5) & (l == 0)] = 2\n"
      "tifffile.imwrite(sys.argv[1] + '/labels.tif', l, imagej=True, resolution=(2, 2),\n"
      "                 metadata={'axes': 'ZYX', 'spacing': 1.0, 'unit': 'um'})\n";
  return test::sharedFixture("cli-surface", script, [](const fs::path& dir) {
    std::ofstream(dir / "make.py") << script;
    return test::runCommand(test::python() + " " + test::shellQuote((dir / "make.py").string()) +
                            " " + test::shellQuote(dir.string())) == 0;
  });
}

TEST(SurfaceCli, ASphereStackGivesTheSphereInMicrometres) {
  const fs::path out = test::scratchDir("cli-surface-sphere") / "sphere.obj";
  int status = 0;
  const std::string text =
      fluxel("surface " + test::shellQuote((stacks() / "sphere.tif").string()) +
                 " --threshold 128 -o " + test::shellQuote(out.string()),
             &status);
  ASSERT_EQ(status, 0) << text;
  EXPECT_NE(text.find("closed          yes"), std::string::npos) << text;
  EXPECT_NE(text.find("µm²"), std::string::npos) << text;
  const MeshFile f = readMeshFile(out);
  const TriangleMesh& m = f.parts.at(0).mesh;
  EXPECT_TRUE(meshIsClosed(m));
  // "N triangles" with thousands apart, as written.
  std::string count = std::to_string(m.triangles.size());
  for (std::size_t at = count.size(); at > 3; at -= 3)
    count.insert(at - 3, ",");
  EXPECT_NE(text.find(": " + count + " triangles"), std::string::npos) << text;
  const double r = 6.0;
  EXPECT_NEAR(std::abs(test::signedVolume(m)), 4.0 / 3.0 * kPi * r * r * r,
              0.01 * 4.0 / 3.0 * kPi * r * r * r);
  const MeshBounds b = meshBounds(m);
  EXPECT_NEAR(b.centre().x, 8.1, 0.05);
  EXPECT_NEAR(b.centre().y, 7.9, 0.05);
  EXPECT_NEAR(b.centre().z, 8.3, 0.1);
}

// Trilinear value of a volume at a world point (voxel centres at i · spacing).
double sample(const Volume& v, const glm::dvec3& world) {
  const glm::dvec3 p = world / v.spacing();
  const Extent e = v.extent();
  const glm::dvec3 hi(e.x - 1, e.y - 1, e.z - 1);
  const glm::dvec3 q = glm::clamp(p, glm::dvec3(0.0), hi);
  const glm::dvec3 f = glm::floor(glm::min(q, hi - 1e-9));
  const glm::dvec3 t = q - f;
  double value = 0.0;
  for (int c = 0; c < 8; ++c) {
    const glm::dvec3 o(c & 1, (c >> 1) & 1, (c >> 2) & 1);
    const double w =
        (o.x > 0 ? t.x : 1 - t.x) * (o.y > 0 ? t.y : 1 - t.y) * (o.z > 0 ? t.z : 1 - t.z);
    const glm::dvec3 at = f + o;
    value += w * v.valueAt(static_cast<std::size_t>(at.x), static_cast<std::size_t>(at.y),
                           static_cast<std::size_t>(at.z));
  }
  return value;
}

TEST(SurfaceCli, TheNucleusSurfaceLandsOnItsStack) {
  const fs::path stack = test::sharedData() / "imagej/nucleus_confocal_widefield_2ch.tif";
  const fs::path out = test::scratchDir("cli-surface-nucleus") / "nucleus.ply";
  int status = 0;
  const std::string text =
      fluxel("surface " + test::shellQuote(stack.string()) + " --channel 0 --threshold 6530 -o " +
                 test::shellQuote(out.string()),
             &status);
  ASSERT_EQ(status, 0) << text;
  EXPECT_NE(text.find("closed          yes"), std::string::npos) << text;
  const TriangleMesh m = readMeshFile(out).parts.at(0).mesh;
  EXPECT_TRUE(meshIsClosed(m));
  const Dataset d = openDataset(stack);
  const Volume& v = d.volume(0);
  // On a grid edge the trilinear value is the edge's linear one: the
  // threshold, at every vertex inside the box; 1.5 µm off along any axis,
  // far from it.
  auto meanMiss = [&](const glm::dvec3& shift) {
    double sum = 0.0;
    std::size_t n = 0;
    const glm::dvec3 box =
        glm::dvec3(v.extent().x - 1, v.extent().y - 1, v.extent().z - 1) * v.spacing();
    for (const glm::vec3& p : m.positions) {
      const glm::dvec3 w = glm::dvec3(p) + shift;
      if (glm::any(glm::lessThan(w, glm::dvec3(0.0))) || glm::any(glm::greaterThan(w, box)))
        continue;
      sum += std::abs(sample(v, w) - 6530.0);
      ++n;
    }
    return sum / static_cast<double>(std::max<std::size_t>(n, 1));
  };
  const double on = meanMiss(glm::dvec3(0.0));
  EXPECT_LT(on, 30.0);
  for (int axis = 0; axis < 3; ++axis) {
    glm::dvec3 shift(0.0);
    shift[axis] = 1.5;
    EXPECT_GT(meanMiss(shift), 10.0 * on) << axis;
  }
}

TEST(SurfaceCli, ALabelSmoothedAndDecimatedStaysClosed) {
  const fs::path dir = test::scratchDir("cli-surface-labels");
  int status = 0;
  const std::string whole =
      fluxel("surface " + test::shellQuote((stacks() / "labels.tif").string()) + " --label 2 -o " +
                 test::shellQuote((dir / "a.stl").string()),
             &status);
  ASSERT_EQ(status, 0) << whole;
  const std::string reduced = fluxel(
      "surface " + test::shellQuote((stacks() / "labels.tif").string()) +
          " --label 2 --smooth 10 --decimate 0.3 -o " + test::shellQuote((dir / "b.stl").string()),
      &status);
  ASSERT_EQ(status, 0) << reduced;
  EXPECT_NE(reduced.find("closed          yes"), std::string::npos) << reduced;
  const TriangleMesh a = readMeshFile(dir / "a.stl").parts.at(0).mesh;
  const TriangleMesh b = readMeshFile(dir / "b.stl").parts.at(0).mesh;
  EXPECT_TRUE(meshIsClosed(b));
  EXPECT_NEAR(static_cast<double>(b.triangles.size()),
              0.3 * static_cast<double>(a.triangles.size()), 2.0);
  // Label 2 is a ball of radius 3.5 µm with label 1 cut out of it.
  const double va = std::abs(test::signedVolume(a)), vb = std::abs(test::signedVolume(b));
  EXPECT_LT(va, 4.0 / 3.0 * kPi * 3.5 * 3.5 * 3.5);
  EXPECT_NEAR(vb, va, 0.05 * va);
}

TEST(SurfaceCli, BadRequestsSayWhatIsWrong) {
  const std::string sphere = "surface " + test::shellQuote((stacks() / "sphere.tif").string());
  const fs::path dir = test::scratchDir("cli-surface-errors");
  const std::string out = test::shellQuote((dir / "s.obj").string());
  struct Case {
    std::string args, says;
  };
  for (const Case& c :
       {Case{sphere + " -o " + out, "--threshold"},
        Case{sphere + " --threshold 1 --channel 3 -o " + out, "no channel 3"},
        Case{sphere + " --threshold 300 -o " + out, "no voxel of channel 0 is at or above 300"},
        Case{sphere + " --threshold 1 -o " + test::shellQuote((dir / "s.vtk").string()), "s.vtk"},
        Case{sphere + " --threshold 1 --decimate 2 -o " + out, "--decimate"}}) {
    int status = 0;
    const std::string text = fluxel(c.args, &status);
    EXPECT_NE(status, 0) << c.args;
    EXPECT_NE(text.find(c.says), std::string::npos) << c.args << ": " << text;
  }
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(SurfaceCli, BenchSurfaceReportsTheSurfaceItTimed) {
  int status = 0;
  const std::string text =
      fluxel("bench surface " + test::shellQuote((stacks() / "sphere.tif").string()) +
                 " --threshold 128 --runs 2",
             &status);
  ASSERT_EQ(status, 0) << text;
  const nlohmann::json j = nlohmann::json::parse(text);
  EXPECT_EQ(j["benchmark"], "surface");
  EXPECT_EQ(j["runs"], 2);
  EXPECT_TRUE(j["closed"].get<bool>());
  EXPECT_GT(j["triangles"].get<std::size_t>(), 100u);
  EXPECT_NEAR(j["volume"].get<double>(), 4.0 / 3.0 * kPi * 216.0, 0.01 * 4.0 / 3.0 * kPi * 216.0);
  EXPECT_GE(j["median_ms"].get<double>(), 0.0);
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

// `fluxel mask` and `fluxel bench mask` through the front door: the written
// masks against the analytic shapes, read back by fluxel and by tifffile.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "core/Mesh.h"
#include "io/MeshReader.h"
#include "io/ReaderRegistry.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

std::string fluxel(const std::string& args, int* status) {
  std::string output;
  *status = test::runCommand(test::shellQuote(test::fluxelBinary().string()) + " " + args, &output);
  return output;
}

std::string quoted(const std::filesystem::path& p) {
  return test::shellQuote(p.string());
}

// A 1-channel sample, 0.5 × 0.5 × 2 µm voxels.
std::filesystem::path sample(const std::filesystem::path& dir, const std::string& size) {
  const auto file = dir / "sample.tif";
  int status = -1;
  const std::string out =
      fluxel("sample " + quoted(file) + " --size " + size + " --channels 1", &status);
  EXPECT_EQ(status, 0) << out;
  return file;
}

struct Comparison {
  std::size_t checked = 0, wrong = 0, inside = 0;
};

// The mask's voxels against `inside` (1, 0, or -1 where too near the
// surface to say) at each voxel centre (i, j, k) · spacing.
template <typename Inside>
Comparison compare(const Volume& mask, std::uint8_t value, Inside inside) {
  Comparison c;
  const Extent e = mask.extent();
  const glm::dvec3 s = mask.spacing();
  const auto v = mask.voxels<std::uint8_t>();
  for (std::size_t k = 0; k < e.z; ++k) {
    for (std::size_t j = 0; j < e.y; ++j) {
      for (std::size_t i = 0; i < e.x; ++i) {
        const int expected = inside(glm::dvec3(i, j, k) * s);
        if (expected < 0)
          continue;
        ++c.checked;
        c.inside += expected == 1 ? 1 : 0;
        const std::uint8_t got = v[mask.index(i, j, k)];
        if (got != (expected == 1 ? value : 0))
          ++c.wrong;
      }
    }
  }
  return c;
}

// The ellipsoid shape, inscribed between the analytic one and the one
// cos(π/48) its size (its facets' angular step).
int inEllipsoid(const glm::dvec3& local, const glm::dvec3& radii) {
  const double q = glm::length(local / radii);
  const double inner = std::cos(std::numbers::pi / 48.0);
  return q < inner - 1e-5 ? 1 : q > 1.0 + 1e-5 ? 0 : -1;
}

TEST(MaskCli, AShapeBecomesAnImageJMaskOnTheDataGrid) {
  const auto dir = test::scratchDir("cli-mask-shape");
  const auto data = sample(dir, "48,44,16");
  const auto out = dir / "ball.tif";
  int status = -1;
  const std::string said = fluxel(
      "mask --shape 'ellipsoid centre=11.3,10.1,15.2 size=14,12,20' "
      "--like " +
          quoted(data) + " -o " + quoted(out),
      &status);
  ASSERT_EQ(status, 0) << said;
  EXPECT_NE(said.find("inside"), std::string::npos) << said;
  const Dataset d = openDataset(out);
  ASSERT_EQ(d.extent(), (Extent{48, 44, 16}));
  EXPECT_EQ(d.type(), VoxelType::UInt8);
  EXPECT_EQ(d.spacing(), glm::dvec3(0.5, 0.5, 2.0));
  const Comparison c = compare(d.volume(0), 255, [](const glm::dvec3& p) {
    return inEllipsoid(p - glm::dvec3(11.3, 10.1, 15.2), {7.0, 6.0, 10.0});
  });
  EXPECT_EQ(c.wrong, 0u);
  EXPECT_GT(c.inside, 1000u);

  // What Fiji reads: an 8-bit stack of 0 and 255 with the data's calibration.
  std::ofstream(dir / "check.py") << "import sys, numpy as np, tifffile\n"
                                     "t = tifffile.TiffFile(sys.argv[1])\n"
                                     "d = t.asarray()\n"
                                     "print(d.shape, d.dtype, sorted(np.unique(d).tolist()), "
                                     "t.imagej_metadata['spacing'], t.imagej_metadata['unit'])\n";
  std::string seen;
  ASSERT_EQ(
      test::runCommand(test::python() + " " + quoted(dir / "check.py") + " " + quoted(out), &seen),
      0)
      << seen;
  EXPECT_EQ(seen, "(16, 44, 48) uint8 [0, 255] 2.0 micron\n");
}

TEST(MaskCli, AMovedShapeAsANrrdLabelImage) {
  const auto dir = test::scratchDir("cli-mask-nrrd");
  const auto data = sample(dir, "50,46,18");
  const auto out = dir / "box.nrrd";
  int status = -1;
  // The box turned 30° about z and placed by --set, as `fluxel render`
  // places it (a shape's translate is its centre).
  const std::string said = fluxel(
      "mask --shape 'box size=9,7,16' --set mesh.rotate=0,0,30 "
      "--set mesh.translate=13.5,10,19 --value 1 --like " +
          quoted(data) + " -o " + quoted(out),
      &status);
  ASSERT_EQ(status, 0) << said;
  const Dataset d = openDataset(out);
  EXPECT_EQ(d.reader(), "nrrd");
  EXPECT_EQ(d.spacing(), glm::dvec3(0.5, 0.5, 2.0));
  EXPECT_EQ(d.unit(), "µm");
  const glm::dmat4 toLocal =
      glm::inverse(glm::rotate(glm::translate(glm::dmat4(1.0), glm::dvec3(13.5, 10.0, 19.0)),
                               glm::radians(30.0), glm::dvec3(0, 0, 1)));
  const Comparison c = compare(d.volume(0), 1, [&](const glm::dvec3& p) {
    const glm::dvec3 q =
        glm::abs(glm::dvec3(toLocal * glm::dvec4(p, 1.0))) / glm::dvec3(4.5, 3.5, 8.0);
    const double m = std::max({q.x, q.y, q.z});
    return m < 1.0 - 1e-5 ? 1 : m > 1.0 + 1e-5 ? 0 : -1;
  });
  EXPECT_EQ(c.wrong, 0u);
  EXPECT_GT(c.inside, 1000u);
}

TEST(MaskCli, ARealSurfaceOnItsOwnStackHoldsItsVolume) {
  const auto dir = test::scratchDir("cli-mask-nucleus");
  const auto mesh = test::sharedData() / "meshes/nucleus_surface_vtk.obj";
  const auto data = test::sharedData() / "imagej/nucleus_confocal_widefield_2ch.tif";
  const auto out = dir / "nucleus.tif";
  int status = -1;
  const std::string said =
      fluxel("mask " + quoted(mesh) + " --like " + quoted(data) + " -o " + quoted(out), &status);
  ASSERT_EQ(status, 0) << said;
  const Dataset d = openDataset(out);
  ASSERT_EQ(d.extent(), (Extent{133, 130, 45}));
  std::size_t inside = 0;
  for (std::uint8_t v : d.volume(0).voxels<std::uint8_t>())
    inside += v != 0 ? 1 : 0;
  const glm::dvec3 s = d.spacing();
  const double voxels = static_cast<double>(inside) * s.x * s.y * s.z;
  const double enclosed = std::abs(test::signedVolume(readMeshFile(mesh).parts[0].mesh));
  EXPECT_NEAR(voxels, enclosed, 0.02 * enclosed);  // 1,625.5 µm³
}

TEST(MaskCli, BadRequestsFailClearlyAndWriteNothing) {
  const auto dir = test::scratchDir("cli-mask-bad");
  const auto data = sample(dir, "16,16,4");
  int status = -1;
  std::string said =
      fluxel("mask --like " + quoted(data) + " -o " + quoted(dir / "m.tif"), &status);
  EXPECT_EQ(status, 1);
  EXPECT_NE(said.find("give a mesh file or a --shape"), std::string::npos) << said;
  said =
      fluxel("mask --shape box --like " + quoted(data) + " -o " + quoted(dir / "m.png"), &status);
  EXPECT_EQ(status, 1);
  EXPECT_NE(said.find(".tif (ImageJ) or .nrrd"), std::string::npos) << said;
  said = fluxel("mask " + quoted(test::sharedData() / "meshes/tetrahedron.surf") +
                    " --part Nowhere --like " + quoted(data) + " -o " + quoted(dir / "m.tif"),
                &status);
  EXPECT_EQ(status, 1);
  EXPECT_NE(said.find("has no part 'Nowhere'"), std::string::npos) << said;
  said = fluxel(
      "mask --shape box --like " + quoted(dir / "missing.tif") + " -o " + quoted(dir / "m.tif"),
      &status);
  EXPECT_EQ(status, 1);
  EXPECT_NE(said.find("missing.tif"), std::string::npos) << said;
  said = fluxel("mask --shape box --like " + quoted(data) + " -o " + quoted(data), &status);
  EXPECT_EQ(status, 1);
  EXPECT_NE(said.find("--like"), std::string::npos) << said;
  EXPECT_FALSE(std::filesystem::exists(dir / "m.tif"));
  EXPECT_FALSE(std::filesystem::exists(dir / "m.png"));
}

TEST(MaskCli, BenchPrintsTheTimesOfEachStep) {
  const auto dir = test::scratchDir("cli-mask-bench");
  const auto data = sample(dir, "32,32,8");
  int status = -1;
  const std::string out = fluxel(
      "bench mask --shape 'ellipsoid size=8,8,8' --like " + quoted(data) + " --runs 2", &status);
  ASSERT_EQ(status, 0) << out;
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j["benchmark"], "mask");
  EXPECT_EQ(j["triangles"], 9024);
  EXPECT_EQ(j["closed"], true);
  EXPECT_EQ(j["size"], nlohmann::json({32, 32, 8}));
  EXPECT_GT(j["inside_voxels"].get<double>(), 0.0);
  for (const char* key : {"topology_ms", "first_mask_ms", "first_total_ms", "moved_mask_ms"})
    EXPECT_GE(j[key].get<double>(), 0.0) << key;
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

// Regions of a dataset in the scene: masks from meshes and label volumes,
// culling and region looks as the parts a view draws, in the project file.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include <glm/geometric.hpp>

#include "core/Error.h"
#include "io/ImageJWriter.h"
#include "io/ProjectFile.h"
#include "process/SampleGenerator.h"
#include "render/CpuRenderer.h"
#include "render/ImageCompare.h"
#include "scene/ProjectScene.h"
#include "scene/Regions.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

namespace fs = std::filesystem;

// The 40 × 36 × 16 sample (0.5 × 0.5 × 2 µm) as a scene of one view.
ProjectScene sampleScene() {
  SampleOptions o;
  o.size = {40, 36, 16};
  o.channels = 2;
  o.seed = 3;
  const fs::path path = test::scratchDir("regions") / "sample.tif";
  writeImageJHyperstack(generateSample(o), path);
  ProjectScene scene;
  DataSource source;
  source.paths = {path.string()};
  addDataset(scene, source);
  return scene;
}

// An ellipsoid shape `size` across at `centre` (µm), as mesh 0, and the
// region inside it as region 0 of the dataset.
void addBallRegion(ProjectScene& scene, glm::vec3 centre, glm::vec3 size) {
  addPreparedMeshes(scene, prepareShape(ShapeKind::Ellipsoid, size, centre));
  ProjectRegion r;
  r.source.mesh = scene.project.meshes.size() - 1;
  scene.project.datasets[0].regions.push_back(r);
}

// Where voxel (x, y, z) of the sample is in the ellipsoid: > 1 outside.
double ellipsoidLevel(std::size_t x, std::size_t y, std::size_t z, glm::dvec3 centre,
                      glm::dvec3 size) {
  const glm::dvec3 p = glm::dvec3(x, y, z) * glm::dvec3(0.5, 0.5, 2.0);
  return glm::length((p - centre) / (0.5 * size));
}

const Volume* keepOf(const FrameRequest& r, std::size_t c) {
  return r.channels.at(c).keep;
}

TEST(Regions, CullingInsideAShapeHidesExactlyItsVoxels) {
  ProjectScene scene = sampleScene();
  const glm::vec3 centre(10, 9, 16), size(12, 10, 14);
  addBallRegion(scene, centre, size);
  scene.project.datasets[0].channels[0].cull = CullMode::Inside;
  scene.project.datasets[0].channels[0].cullRegion = 0;
  const FrameRequest r = viewRequest(scene, 0, 48, 48);
  ASSERT_EQ(r.channels.size(), 2u);  // channel 1 is drawn whole
  ASSERT_NE(keepOf(r, 0), nullptr);
  EXPECT_EQ(keepOf(r, 1), nullptr);
  EXPECT_EQ(r.channels[0].layer, 0);
  EXPECT_EQ(r.channels[1].layer, 1);
  const Volume& keep = *keepOf(r, 0);
  std::size_t inside = 0, checked = 0;
  for (std::size_t z = 0; z < 16; ++z) {
    for (std::size_t y = 0; y < 36; ++y) {
      for (std::size_t x = 0; x < 40; ++x) {
        const double level = ellipsoidLevel(x, y, z, centre, size);
        const int k = keep.voxels<std::uint8_t>()[keep.index(x, y, z)];
        // The shape is a polygon: away from its surface, exact.
        if (level < 0.93) {
          EXPECT_EQ(k, 0) << x << "," << y << "," << z;
          ++inside;
        } else if (level > 1.02) {
          EXPECT_EQ(k, 1) << x << "," << y << "," << z;
        }
        ++checked;
      }
    }
  }
  EXPECT_GT(inside, 300u);
  // Outside culling keeps only the inside.
  scene.project.datasets[0].channels[0].cull = CullMode::Outside;
  const FrameRequest outside = viewRequest(scene, 0, 48, 48);
  const Volume& kept = *keepOf(outside, 0);
  EXPECT_EQ(kept.voxels<std::uint8_t>()[kept.index(20, 18, 8)], 1);
  EXPECT_EQ(kept.voxels<std::uint8_t>()[kept.index(1, 1, 1)], 0);
}

TEST(Regions, TheCulledPictureIsTheDataZeroedThere) {
  ProjectScene scene = sampleScene();
  addBallRegion(scene, glm::vec3(10, 9, 16), glm::vec3(12, 10, 14));
  for (ChannelSettings& s : scene.project.datasets[0].channels) {
    s.cull = CullMode::Inside;
    s.alpha = 0.8f;
  }
  scene.project.views[0].meshes.clear();  // the mask without its surface
  const FrameRequest culled = viewRequest(scene, 0, 64, 64);
  FrameRequest zeroed = culled;
  std::vector<Volume> copies;
  copies.reserve(culled.channels.size());
  for (std::size_t c = 0; c < culled.channels.size(); ++c) {
    Volume copy = culled.channels[c].volume->clone();
    const auto keep = culled.channels[c].keep->voxels<std::uint8_t>();
    visitVoxelType(copy.type(), [&](auto tag) {
      using T = decltype(tag);
      auto v = copy.voxels<T>();
      for (std::size_t i = 0; i < v.size(); ++i)
        v[i] = keep[i] ? v[i] : T{};
    });
    copies.push_back(std::move(copy));
    zeroed.channels[c].volume = &copies.back();
    zeroed.channels[c].keep = nullptr;
  }
  CpuRenderer reference;
  const Image a = reference.render(culled), b = reference.render(zeroed);
  EXPECT_EQ(test::compareImages(a, b).max, 0);
  scene.project.datasets[0].channels[0].cull = CullMode::None;
  scene.project.datasets[0].channels[1].cull = CullMode::None;
  const test::ImageDiff changed =
      test::compareImages(a, reference.render(viewRequest(scene, 0, 64, 64)));
  EXPECT_GT(changed.mean, 0.2);
  EXPECT_GT(changed.max, 40);
}

TEST(Regions, AMovedMeshRemakesItsMaskInPlaceUnlessHeld) {
  ProjectScene scene = sampleScene();
  addBallRegion(scene, glm::vec3(10, 9, 16), glm::vec3(8, 8, 8));
  scene.project.datasets[0].channels[0].cull = CullMode::Inside;
  const FrameRequest before = viewRequest(scene, 0, 32, 32);
  const Volume* keep = keepOf(before, 0);
  const std::uint64_t version = keep->version();
  EXPECT_EQ(keep->voxels<std::uint8_t>()[keep->index(20, 18, 8)], 0);
  scene.regions->setHeld(true);  // dragging: the old mask is drawn
  scene.project.meshes[0].settings.translate += glm::vec3(6, 0, 0);
  EXPECT_EQ(keepOf(viewRequest(scene, 0, 32, 32), 0)->version(), version);
  scene.regions->setHeld(false);  // released: made again, in the same volume
  const FrameRequest after = viewRequest(scene, 0, 32, 32);
  EXPECT_EQ(keepOf(after, 0), keep);
  EXPECT_GT(keep->version(), version);
  EXPECT_EQ(keep->voxels<std::uint8_t>()[keep->index(20, 18, 8)], 1);
  EXPECT_EQ(keep->voxels<std::uint8_t>()[keep->index(32, 18, 8)], 0);
}

TEST(Regions, EachVoxelBelongsToTheLastRegionWithALook) {
  ProjectScene scene = sampleScene();
  addBallRegion(scene, glm::vec3(8, 9, 16), glm::vec3(10, 10, 16));
  addBallRegion(scene, glm::vec3(13, 9, 16), glm::vec3(10, 10, 16));
  ProjectDataset& ds = scene.project.datasets[0];
  setRegionLook(ds, 0, 0, "color", SettingValue(glm::vec3(1, 0, 0)));
  setRegionLook(ds, 0, 1, "color", SettingValue(glm::vec3(0, 0, 1)));
  setRegionLook(ds, 0, 1, "alpha", SettingValue(0.25));
  const FrameRequest r = viewRequest(scene, 0, 32, 32);
  ASSERT_EQ(r.channels.size(), 4u);  // channel 0's own part and two regions, channel 1
  EXPECT_EQ(r.channels[0].settings.color, ds.channels[0].color);
  EXPECT_EQ(r.channels[1].settings.color, glm::vec3(1, 0, 0));
  EXPECT_EQ(r.channels[2].settings.color, glm::vec3(0, 0, 1));
  EXPECT_FLOAT_EQ(r.channels[2].settings.alpha, 0.25f);
  EXPECT_FLOAT_EQ(r.channels[1].settings.alpha, ds.channels[0].alpha);
  for (std::size_t c = 0; c < 3; ++c)
    EXPECT_EQ(r.channels[c].layer, 0);
  EXPECT_EQ(r.channels[3].layer, 1);
  // (21, 18, 8) is at x = 10.5 µm: in both balls, so in the later region;
  // (12, 18, 8) at 6 µm is in the first only; (2, 2, 1) in neither.
  auto part = [&](std::size_t x, std::size_t y, std::size_t z) {
    int owner = -1, owners = 0;
    for (int p = 0; p < 3; ++p) {
      const Volume& k = *r.channels[static_cast<std::size_t>(p)].keep;
      if (k.voxels<std::uint8_t>()[k.index(x, y, z)] != 0) {
        owner = p;
        ++owners;
      }
    }
    EXPECT_EQ(owners, 1) << "each voxel in exactly one part";
    return owner;
  };
  EXPECT_EQ(part(21, 18, 8), 2);
  EXPECT_EQ(part(12, 18, 8), 1);
  EXPECT_EQ(part(2, 2, 1), 0);
  // A look that hides its region leaves the part out.
  setRegionLook(ds, 0, 0, "visible", SettingValue(false));
  EXPECT_EQ(viewRequest(scene, 0, 32, 32).channels.size(), 3u);
}

TEST(Regions, LabelVolumesFromOtherToolsBecomeRegions) {
  const fs::path dir = test::pythonFixture("labels", "tests/fixtures/make_label_fixtures.py");
  const std::vector<ProjectRegion> all = labelRegions((dir / "cellpose16.tif").string(), {}, false);
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0].source.label, 1u);
  EXPECT_EQ(all[1].source.label, 2u);
  EXPECT_EQ(all[2].source.label, 700u);
  EXPECT_EQ(labelRegions((dir / "imagej8.tif").string(), {2}, false).size(), 1u);
  EXPECT_THROW(labelRegions((dir / "imagej8.tif").string(), {700}, false), Error);
  EXPECT_THROW(labelRegions((dir / "float.tif").string(), {}, false), Error);

  ProjectScene scene = sampleScene();
  ProjectDataset& ds = scene.project.datasets[0];
  ds.regions = all;
  for (const ProjectRegion& r : labelRegions((dir / "mask8.tif").string(), {}, true))
    ds.regions.push_back(r);
  ds.channels[0].cull = CullMode::Outside;  // only label 2
  ds.channels[0].cullRegion = 1;
  ds.channels[1].cull = CullMode::Inside;  // not where the Fiji mask is
  ds.channels[1].cullRegion = 3;
  const FrameRequest r = viewRequest(scene, 0, 32, 32);
  const Volume& k0 = *keepOf(r, 0);
  const Volume& k1 = *keepOf(r, 1);
  for (std::size_t z = 0; z < 16; ++z) {
    for (std::size_t y = 0; y < 36; ++y) {
      for (std::size_t x = 0; x < 40; ++x) {
        const bool inBox2 = x >= 20 && x < 34 && y >= 10 && y < 30 && z >= 4 && z < 14;
        ASSERT_EQ(k0.voxels<std::uint8_t>()[k0.index(x, y, z)], inBox2 ? 1 : 0);
        ASSERT_EQ(k1.voxels<std::uint8_t>()[k1.index(x, y, z)], inBox2 ? 0 : 1);
      }
    }
  }
  // A label volume of another size is refused, naming it.
  ds.regions[1].source.labels = (dir / "wrongsize.tif").string();
  try {
    viewRequest(scene, 0, 32, 32);
    ADD_FAILURE() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("wrongsize.tif"), std::string::npos) << e.what();
  }
}

TEST(Regions, ProjectFilesKeepRegionsLooksAndCulling) {
  ProjectScene scene = sampleScene();
  addBallRegion(scene, glm::vec3(10, 9, 16), glm::vec3(8, 8, 8));
  const fs::path dir = test::pythonFixture("labels", "tests/fixtures/make_label_fixtures.py");
  ProjectDataset& ds = scene.project.datasets[0];
  ds.regions.push_back(labelRegions((dir / "cellpose16.tif").string(), {2}, false)[0]);
  ds.regions[1].name = "cell 2";
  ds.channels[1].cull = CullMode::Outside;
  ds.channels[1].cullRegion = 1;
  setRegionLook(ds, 0, 0, "color", SettingValue(glm::vec3(1, 0.5f, 0)));
  setRegionLook(ds, 0, 1, "gamma", SettingValue(2.0));
  const fs::path file = test::scratchDir("regions-project") / "p.fluxel";
  writeProject(scene.project, file);
  const Project p = readProject(file).project;
  ASSERT_EQ(p.datasets[0].regions.size(), 2u);
  EXPECT_EQ(p.datasets[0].regions[0].source, ds.regions[0].source);
  EXPECT_EQ(p.datasets[0].regions[1].source, ds.regions[1].source);
  EXPECT_EQ(p.datasets[0].regions[1].name, "cell 2");
  EXPECT_EQ(p.datasets[0].channels[1].cull, CullMode::Outside);
  EXPECT_EQ(p.datasets[0].channels[1].cullRegion, 1u);
  EXPECT_EQ(regionSettings(p.datasets[0], 0, 0).color, glm::vec3(1, 0.5f, 0));
  EXPECT_FLOAT_EQ(regionSettings(p.datasets[0], 0, 1).gamma, 2.0f);
  EXPECT_FLOAT_EQ(regionSettings(p.datasets[0], 0, 1).alpha, ds.channels[0].alpha);

  // Wrong references name the place in the file.
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  const std::string good = text.str();
  auto fails = [&](const std::string& from, const std::string& to, const std::string& where) {
    std::string bad = good;
    const std::size_t at = bad.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    bad.replace(at, from.size(), to);
    try {
      parseProject(bad, file);
      ADD_FAILURE() << "accepted " << to;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(where), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("p.fluxel"), std::string::npos) << e.what();
    }
  };
  fails("\"cull_region\": 1.0", "\"cull_region\": 7", "datasets[0].channels[1].cull_region");
  fails("\"region\": 1", "\"region\": 9", "datasets[0].channels[0].regions[1].region");
  fails("\"mesh\": 0", "\"mesh\": 4", "datasets[0].regions[0].mesh");
  fails("\"gamma\": 2.0", "\"cull\": \"inside\"", "culling is the channel's");
}

// A version-2 file (meshes, no regions) keeps opening: no regions, nothing
// culled, saved again as the current version.
TEST(Regions, VersionTwoFileStillOpens) {
  const fs::path dir = test::scratchDir("project-v2");
  SampleOptions o;
  o.size = {40, 36, 16};
  o.channels = 2;
  writeImageJHyperstack(generateSample(o), dir / "sample.tif");
  fs::copy_file(test::sourceDir() / "tests/fixtures/projects/version2.fluxel", dir / "v2.fluxel",
                fs::copy_options::overwrite_existing);
  const OpenedProject opened = readProject(dir / "v2.fluxel");
  const Project& p = opened.project;
  ASSERT_EQ(p.meshes.size(), 1u);
  EXPECT_EQ(p.meshes[0].source.shape, ShapeKind::Ellipsoid);
  EXPECT_EQ(p.views[0].settings.peelLayers, 3);
  EXPECT_TRUE(p.datasets[0].regions.empty());
  EXPECT_EQ(p.datasets[0].channels[0].cull, CullMode::None);
  const std::string saved = formatProject(p, dir / "v3.fluxel");
  EXPECT_NE(saved.find("\"version\": " + std::to_string(kProjectFormatVersion)), std::string::npos);
  const ProjectScene scene = loadScene(p);
  EXPECT_EQ(viewRequest(scene, 0, 16, 16).channels.size(), 2u);
}

// A version-3 file (regions, no series) keeps opening: the first series of
// its data at the finest level, its regions and culling as saved.
TEST(Regions, VersionThreeFileStillOpens) {
  const fs::path dir = test::scratchDir("project-v3");
  SampleOptions o;
  o.size = {40, 36, 16};
  o.channels = 2;
  writeImageJHyperstack(generateSample(o), dir / "sample.tif");
  fs::copy_file(test::sourceDir() / "tests/fixtures/projects/version3.fluxel", dir / "v3.fluxel",
                fs::copy_options::overwrite_existing);
  const OpenedProject opened = readProject(dir / "v3.fluxel");
  const Project& p = opened.project;
  EXPECT_FALSE(p.datasets[0].source.series.has_value());
  EXPECT_FALSE(p.datasets[0].source.level.has_value());
  ASSERT_EQ(p.datasets[0].regions.size(), 1u);
  EXPECT_EQ(p.datasets[0].channels[1].cull, CullMode::Inside);
  const std::string saved = formatProject(p, dir / "v4.fluxel");
  EXPECT_NE(saved.find("\"version\": " + std::to_string(kProjectFormatVersion)), std::string::npos);
  EXPECT_EQ(saved.find("\"series\""), std::string::npos);
  const ProjectScene scene = loadScene(p);
  EXPECT_EQ(scene.datasets[0].data->extent(), (Extent{40, 36, 16}));
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

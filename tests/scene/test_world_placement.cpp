// Several datasets of different extents and spacings in one view: placed in
// one world frame by their spacing and placement, resampled onto one grid,
// drawn together in depth order by every renderer.
#include <gtest/gtest.h>

#include <cstdint>

#include "process/Resample.h"
#include "render/CpuRenderer.h"
#include "render/ImageCompare.h"
#include "render/RenderEngine.h"
#include "scene/ProjectScene.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

// A dataset of one channel whose voxels are 255 in planes [z0, z1], 0 elsewhere.
Dataset slab(Extent e, double spacing, std::size_t z0, std::size_t z1) {
  Volume v = Volume::allocate(VoxelType::UInt8, e);
  auto voxels = v.voxels<std::uint8_t>();
  for (std::size_t z = 0; z < e.z; ++z) {
    const std::uint8_t value = z >= z0 && z <= z1 ? 255 : 0;
    std::fill(voxels.begin() + static_cast<std::ptrdiff_t>(z * e.x * e.y),
              voxels.begin() + static_cast<std::ptrdiff_t>((z + 1) * e.x * e.y), value);
  }
  v.setSpacing(glm::dvec3(spacing));
  v.setUnit("µm");
  Dataset d({ChannelInfo{}}, 1);
  d.setVolume(0, 0, std::move(v));
  return d;
}

ChannelSettings opaque(glm::vec3 color) {
  ChannelSettings s;
  s.color = color;
  s.alpha = 1.0f;
  s.low = 0.1f;
  s.shading = false;
  s.rangeMin = 0.0f;
  s.rangeMax = 255.0f;
  return s;
}

// A red slab in front (z 0–4 µm of a 1 µm grid) and a green one behind it
// (z 6–8 µm of a 2 µm grid half the voxels across), in one view.
ProjectScene twoGrids() {
  ProjectScene scene;
  scene.project.datasets.resize(2);
  scene.project.datasets[0].name = "fine";
  scene.project.datasets[0].channels = {opaque({1, 0, 0})};
  scene.project.datasets[1].name = "coarse";
  scene.project.datasets[1].channels = {opaque({0, 1, 0})};
  scene.datasets.resize(2);
  scene.datasets[0].data = slab({20, 20, 10}, 1.0, 0, 4);
  scene.datasets[1].data = slab({10, 10, 5}, 2.0, 3, 4);
  ProjectView view;
  view.datasets = {0, 1};
  view.settings.camera.projection = Projection::Orthographic;
  scene.project.views.push_back(view);
  return scene;
}

TEST(WorldPlacement, DatasetsOfOneGridAreDrawnFromTheirOwnVoxels) {
  ProjectScene scene = twoGrids();
  scene.datasets[1].data = slab({20, 20, 10}, 1.0, 6, 8);
  EXPECT_FALSE(viewNeedsPlacing(scene, 0));
  const FrameRequest r = viewRequest(scene, 0, 32, 32);
  EXPECT_EQ(r.channels[1].volume, &scene.datasets[1].data->volume(0));
  // Moved, the same data need a common grid.
  scene.project.datasets[1].placement.offset = {3.0, 0.0, 0.0};
  EXPECT_TRUE(viewNeedsPlacing(scene, 0));
}

TEST(WorldPlacement, TheSameSpacingInOtherUnitsIsOneGrid) {
  // 1 µm and 1000 nm: the same place in the world, written differently; the
  // view draws them on one grid in µm.
  ProjectScene scene = twoGrids();
  scene.datasets[1].data = slab({20, 20, 10}, 1000.0, 6, 8);
  scene.datasets[1].data->setSpacing(glm::dvec3(1000.0), "nm");
  EXPECT_TRUE(viewNeedsPlacing(scene, 0));
  const FrameRequest r = viewRequest(scene, 0, 32, 32);
  EXPECT_EQ(r.channels[0].volume->spacing(), glm::dvec3(1.0));
  EXPECT_EQ(r.channels[1].volume->extent(), (Extent{20, 20, 10}));
  EXPECT_EQ(r.channels[1].volume->voxels<std::uint8_t>()[(7 * 20 + 5) * 20 + 5], 255);
  EXPECT_NO_THROW(CpuRenderer().render(r));
}

TEST(WorldPlacement, DatasetsOfOtherGridsShareTheViewsGrid) {
  ProjectScene scene = twoGrids();
  ASSERT_TRUE(viewNeedsPlacing(scene, 0));
  const FrameRequest r = viewRequest(scene, 0, 64, 64);
  ASSERT_EQ(r.channels.size(), 2u);
  const Volume& fine = *r.channels[0].volume;
  const Volume& coarse = *r.channels[1].volume;
  EXPECT_EQ(fine.extent(), coarse.extent());
  EXPECT_EQ(fine.spacing(), glm::dvec3(1.0));
  // The union: x and y -1 … 19.5, z -1 … 9.5 (the coarse box reaches -1) → 21² × 11
  // cells on the fine grid's voxel centres, the fine data copied exactly.
  EXPECT_EQ(fine.extent(), (Extent{21, 21, 11}));
  const Volume& own = scene.datasets[0].data->volume(0);
  for (std::size_t z = 0; z < 10; ++z) {
    for (std::size_t y = 0; y < 20; ++y) {
      for (std::size_t x = 0; x < 20; ++x) {
        ASSERT_EQ(fine.voxels<std::uint8_t>()[((z + 1) * 21 + y + 1) * 21 + x + 1],
                  own.voxels<std::uint8_t>()[(z * 20 + y) * 20 + x]);
      }
    }
  }
  // The coarse slab, world z 6 … 8, lands on grid planes 7 … 9.
  EXPECT_EQ(coarse.voxels<std::uint8_t>()[(8 * 21 + 10) * 21 + 10], 255);
  EXPECT_EQ(coarse.voxels<std::uint8_t>()[(3 * 21 + 10) * 21 + 10], 0);
  // Asked again, the same volumes (cached), and the camera frames them all.
  EXPECT_EQ(viewRequest(scene, 0, 64, 64).channels[1].volume, &coarse);
  EXPECT_EQ(startingCamera(scene, 0).zoom, 1.0f);
}

TEST(WorldPlacement, EveryRendererDrawsThemInDepthOrder) {
  const ProjectScene scene = twoGrids();
  for (EngineChoice choice : {EngineChoice::Reference, EngineChoice::Cpu, EngineChoice::Gl}) {
    RenderEngine engine = makeRenderEngine(choice);
    Image front, back;
    {
      FrameRequest r = viewRequest(scene, 0, 48, 48);
      r.jitter = false;
      front = engine.renderer->render(r);
      r.view.camera.rotation = {0.0f, 180.0f, 0.0f};  // from behind
      back = engine.renderer->render(r);
    }
    const std::uint8_t* f = &front.rgba[(24 * 48 + 24) * 4];
    const std::uint8_t* b = &back.rgba[(24 * 48 + 24) * 4];
    EXPECT_GT(f[0], 150) << engine.description;  // red in front
    EXPECT_LT(f[1], 40) << engine.description;
    EXPECT_GT(b[1], 150) << engine.description;  // green in front from behind
    EXPECT_LT(b[0], 40) << engine.description;
    if (choice != EngineChoice::Reference) {
      FrameRequest r = viewRequest(scene, 0, 48, 48);
      r.view.camera.rotation = {20.0f, 30.0f, 0.0f};
      const Image oracle = CpuRenderer().render(r);
      const test::ImageDiff d = test::compareImages(engine.renderer->render(r), oracle);
      EXPECT_TRUE(test::withinRenderTolerance(d))
          << engine.description << ": mean " << d.mean << ", p99 " << d.p99;
    }
  }
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

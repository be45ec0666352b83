// Meshes in the scene: a surface exported from a stack by another tool
// lands on the stack's voxels, shapes and mesh files join the views, and
// what a view draws follows the mesh settings.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "io/ImageJWriter.h"
#include "io/MeshReader.h"
#include "io/PngFile.h"
#include "process/SampleGenerator.h"
#include "render/CpuRenderer.h"
#include "render/ImageCompare.h"
#include "render/cpu/CpuRayCaster.h"
#include "scene/ProjectScene.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

// The nucleus surface in ../shared/data was made by VTK from channel 0 of
// the nucleus stack, in µm with voxel (i, j, k) at (i, j, k) · spacing (the
// convention of Fiji's 3D Viewer, VTK and Amira). Placed by our world frame
// it sits on the nucleus's edge: the voxels at its vertices are near the
// iso value it was cut at (6530, after smoothing), and a mesh flipped in y
// or shifted by a few voxels is not.
TEST(SceneMeshes, AnExportedSurfaceLandsOnItsStack) {
  ProjectScene scene;
  addDataset(
      scene,
      DataSource{{(test::sharedData() / "imagej/nucleus_confocal_widefield_2ch.tif").string()},
                 false,
                 {},
                 {},
                 {},
                 {}});
  addPreparedMeshes(
      scene, prepareMeshFile((test::sharedData() / "meshes/nucleus_surface_vtk.obj").string()));
  const FrameRequest r = viewRequest(scene, 0, 32, 32);
  ASSERT_EQ(r.meshes.size(), 1u);
  const Volume& v = *r.channels[0].volume;
  const glm::dvec3 spacing = v.spacing();
  // How far the voxels at the vertices are from the iso value, on average.
  auto misfit = [&](const glm::mat4& toWorld, glm::vec3 shift) {
    double sum = 0.0;
    std::size_t n = 0;
    for (const glm::vec3& p : r.meshes[0].mesh->positions) {
      const glm::vec3 w = glm::vec3(toWorld * glm::vec4(p, 1.0f)) + shift - r.gridOrigin;
      const long i = std::lround(w.x / spacing.x), j = std::lround(w.y / spacing.y),
                 k = std::lround(w.z / spacing.z);
      if (i < 0 || j < 0 || k < 0 || i >= static_cast<long>(v.extent().x) ||
          j >= static_cast<long>(v.extent().y) || k >= static_cast<long>(v.extent().z))
        continue;
      sum += std::abs(v.valueAt(static_cast<std::size_t>(i), static_cast<std::size_t>(j),
                                static_cast<std::size_t>(k)) -
                      6530.0);
      ++n;
    }
    return sum / static_cast<double>(n);
  };
  const glm::mat4 placed = r.meshes[0].toWorld;
  const double fit = misfit(placed, glm::vec3(0.0f));
  for (int axis = 0; axis < 3; ++axis) {
    for (float d : {-1.5f, 1.5f}) {
      glm::vec3 shift(0.0f);
      shift[axis] = d;
      EXPECT_LT(fit, misfit(placed, shift)) << "shifted " << d << " µm along axis " << axis;
    }
  }
  // Flipped in y about the data's centre (a tool counting y upwards).
  MeshSettings flipped = scene.project.meshes[0].settings;
  flipped.flip = MeshFlip::Y;
  EXPECT_LT(fit, misfit(meshToWorld(flipped, scene.meshes[0].bounds, viewDataCentre(scene, 0)),
                        glm::vec3(0.0f)));
}

TEST(SceneMeshes, ShapesAndFilesJoinTheViewsAndFollowTheirSettings) {
  ProjectScene scene;
  addDataset(
      scene,
      DataSource{{(test::sharedData() / "imagej/nucleus_confocal_widefield_2ch.tif").string()},
                 false,
                 {},
                 {},
                 {},
                 {}});
  const std::size_t first = addPreparedMeshes(
      scene, prepareMeshFile((test::sharedData() / "meshes/tetrahedron.surf").string()));
  EXPECT_EQ(first, 0u);
  EXPECT_EQ(scene.project.meshes[0].source.part, "");                     // a file of one part
  EXPECT_EQ(scene.project.meshes[0].settings.color, glm::vec3(1, 0, 0));  // the material's
  const glm::vec3 centre = viewDataCentre(scene, 0);
  // The nucleus stack is 133 × 130 × 45 voxels.
  const glm::dvec3 spacing = scene.datasets[0].data->spacing();
  EXPECT_NEAR(centre.x, 66.0 * spacing.x, 1e-4);
  EXPECT_NEAR(centre.z, 22.0 * spacing.z, 1e-4);
  addPreparedMeshes(scene, prepareShape(ShapeKind::Box, {5, 5, 5}, centre));
  ASSERT_EQ(scene.project.views[0].meshes, (std::vector<std::size_t>{0, 1}));
  FrameRequest r = viewRequest(scene, 0, 32, 32);
  ASSERT_EQ(r.meshes.size(), 2u);
  const glm::vec3 boxCentre = glm::vec3(r.meshes[1].toWorld * glm::vec4(0, 0, 0, 1));
  EXPECT_NEAR(glm::length(boxCentre - centre), 0.0f, 1e-4f);
  EXPECT_FLOAT_EQ(r.meshes[1].opacity, 0.5f);
  scene.project.meshes[0].settings.visible = false;
  r = viewRequest(scene, 0, 32, 32);
  EXPECT_EQ(r.meshes.size(), 1u);
  // A missing mesh file is noted, not thrown.
  scene.project.meshes[0].source.path = "/nonexistent/brain.surf";
  loadMesh(scene, 0);
  EXPECT_FALSE(scene.meshes[0].mesh);
  EXPECT_NE(scene.meshes[0].problem.find("brain.surf"), std::string::npos);
}

// Every mesh of ../shared/data/meshes loads and renders inside a sample
// volume, scaled and moved there (they come from other frames): the mesh
// covers a good part of the frame, and the CPU ray caster draws what the
// reference does. The pictures are left in the test output to look at.
TEST(SceneMeshes, EverySharedMeshRendersInsideTheSample) {
  const auto dir = test::scratchDir("shared-meshes");
  SampleOptions o;
  o.size = {96, 96, 32};
  writeImageJHyperstack(generateSample(o), dir / "sample.tif");
  const char* files[] = {
      "fly_DA1_neuron.ply",      "fly_lateral_horn.obj",        "fly_neuropil.obj",
      "nucleus_surface_vtk.obj", "zebrafish_brain_outline.obj", "tetrahedron.surf",
      "tetrahedron-bin.surf",    "tetrahedron_nocol.surf"};
  CpuRayCaster caster;
  for (const char* name : files) {
    ProjectScene scene;
    addDataset(scene, DataSource{{(dir / "sample.tif").string()}, false, {}, {}, {}, {}});
    addPreparedMeshes(scene, prepareMeshFile((test::sharedData() / "meshes" / name).string()));
    ASSERT_EQ(scene.meshes.size(), 1u) << name;
    // Fit into the middle of the sample's box.
    const MeshBounds b = scene.meshes[0].bounds;
    const glm::dvec3 spacing = scene.datasets[0].data->spacing();
    const glm::vec3 box = glm::vec3(96.0 * spacing.x, 96.0 * spacing.y, 32.0 * spacing.z);
    const glm::vec3 size = b.max - b.min;
    const float scale = 0.8f * std::min({box.x / size.x, box.y / size.y, box.z / size.z});
    MeshSettings& s = scene.project.meshes[0].settings;
    s.scale = glm::vec3(scale);
    s.translate = viewDataCentre(scene, 0) - b.centre();
    s.opacity = 0.6f;
    scene.project.views[0].settings.camera.rotation = {20, -30, 0};
    const FrameRequest r = viewRequest(scene, 0, 160, 160);
    const Image fast = caster.render(r);
    const Image reference = CpuRenderer().render(r);
    writePng(fast, dir / (std::string(name) + ".png"));
    const test::ImageDiff d = test::compareImages(reference, fast);
    EXPECT_LE(d.max, 12) << name;
    EXPECT_LT(d.mean, 0.3) << name;
    // Without the mesh the frame differs where the mesh is.
    FrameRequest alone = r;
    alone.meshes.clear();
    const Image volume = caster.render(alone);
    std::size_t changed = 0;
    for (std::size_t i = 0; i < volume.rgba.size(); i += 4)
      changed += volume.rgba[i] != fast.rgba[i] || volume.rgba[i + 2] != fast.rgba[i + 2] ? 1 : 0;
    EXPECT_GT(changed, 160u * 160u / 400) << name;
  }
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

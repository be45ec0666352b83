// Meshes drawn with the volume: an opaque surface hides what lies behind it,
// translucent surfaces composite in depth order as the reference's exact
// ray-triangle hits do, N peel layers differ from more only where more
// surfaces overlap, and a mesh's transform moves its picture. Each case for
// the CPU ray caster and the GL ray caster against the reference.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "process/SampleGenerator.h"
#include "render/CpuRenderer.h"
#include "render/ImageCompare.h"
#include "render/MeshScene.h"
#include "render/RenderTestSupport.h"
#include "render/cpu/CpuRayCaster.h"
#include "render/cpu/MeshRaster.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

const Dataset& sample() {
  return test::smallSample();
}

// The sample's voxels are 0.5 × 0.5 × 2 µm with voxel 0's centre at the
// origin: its box spans -0.25 to 23.75, -0.25 to 21.75 and -1 to 39 µm.
const TriangleMesh& sphere() {
  static const TriangleMesh m = makeShape(ShapeKind::Ellipsoid, glm::vec3(16.0f));
  return m;
}
const TriangleMesh& smallSphere() {
  static const TriangleMesh m = makeShape(ShapeKind::Ellipsoid, glm::vec3(8.0f));
  return m;
}

FrameRequest baseRequest() {
  FrameRequest r = test::smallSampleRequest(72, 64, {20, -30, 0});
  r.jitter = false;
  return r;
}

RenderMesh meshAt(const TriangleMesh& mesh, glm::vec3 centre, glm::vec3 color, float opacity,
                  bool lighting) {
  MeshSettings s;
  s.translate = centre;  // the shape is centred on the origin
  RenderMesh m;
  m.mesh = &mesh;
  m.toWorld = meshToWorld(s, meshBounds(mesh), glm::vec3(0.0f));
  m.color = color;
  m.opacity = opacity;
  m.lighting = lighting;
  return m;
}

CpuRayCaster& rayCaster() {
  static CpuRayCaster caster;
  return caster;
}

// Surfaces per pixel, up to 8: what the rasterizer finds.
SurfaceLayers surfaceCounts(const FrameRequest& r) {
  return rasterizeSurfaces(frameMeshes(r), makeRayGeometry(r), r, 8, 0);
}

void expectMatches(const char* name, const Image& reference, const Image& image, int maxAllowed,
                   double meanAllowed) {
  const test::ImageDiff d = test::compareImages(reference, image);
  const bool ok = d.max <= maxAllowed && d.mean <= meanAllowed;
  EXPECT_TRUE(ok) << name << ": max " << d.max << ", mean " << d.mean << ", p99 " << d.p99
                  << "; images in " << (ok ? "" : test::writeFailureImages(name, reference, image));
}

void expectWithinTolerance(const char* name, const Image& reference, const Image& image) {
  const test::ImageDiff d = test::compareImages(reference, image);
  const bool ok = test::withinRenderTolerance(d);
  EXPECT_TRUE(ok) << name << ": mean " << d.mean << ", p99 " << d.p99 << "; images in "
                  << (ok ? "" : test::writeFailureImages(name, reference, image));
}

// The sample with nothing in front of z = 24 µm: what a surface there
// covers has no volume in front of it.
const std::vector<Volume>& backHalf() {
  static const std::vector<Volume> volumes = [] {
    std::vector<Volume> out;
    for (std::size_t c = 0; c < sample().channelCount(); ++c) {
      Volume v = sample().volume(c).clone();
      const Extent e = v.extent();
      auto voxels = v.voxels<std::uint8_t>();
      std::fill(voxels.begin(), voxels.begin() + static_cast<std::ptrdiff_t>(e.x * e.y * 12), 0);
      out.push_back(std::move(v));
    }
    return out;
  }();
  return volumes;
}

// An opaque, flat-coloured sphere in front of part of the volume: where it
// covers a pixel the pixel is exactly its colour, elsewhere exactly the
// volume alone.
TEST(Meshes, OpaqueSphereHidesExactlyWhatLiesBehindIt) {
  FrameRequest alone = baseRequest();
  for (std::size_t c = 0; c < alone.channels.size(); ++c)
    alone.channels[c].volume = &backHalf()[c];
  FrameRequest r = alone;
  r.meshes.push_back(meshAt(sphere(), {8, 8, 12}, {1.0f, 0.5f, 0.0f}, 1.0f, false));
  const SurfaceLayers layers = surfaceCounts(r);
  struct Case {
    const char* name;
    Renderer* renderer;
  };
  CpuRenderer reference;
  const Case cases[] = {
      {"reference", &reference}, {"ray caster", &rayCaster()}, {"gl", &test::glRenderer()}};
  for (const Case& c : cases) {
    const Image withMesh = c.renderer->render(r);
    const Image volume = c.renderer->render(alone);
    std::size_t covered = 0, mismatched = 0;
    for (std::size_t y = 0; y < r.height; ++y) {
      for (std::size_t x = 0; x < r.width; ++x) {
        const std::uint8_t* p = withMesh.pixel(x, y);
        const std::uint8_t* v = volume.pixel(x, y);
        if (layers.countAt(x, y) > 0) {
          ++covered;
          mismatched += (p[0] != 255 || std::abs(p[1] - 128) > 1 || p[2] != 0) ? 1 : 0;
        } else {
          mismatched += (p[0] != v[0] || p[1] != v[1] || p[2] != v[2]) ? 1 : 0;
        }
      }
    }
    EXPECT_GT(covered, 300u) << c.name;
    // The rasterizer's coverage and the reference's ray hits may disagree
    // on a pixel whose centre lies on the silhouette.
    EXPECT_LE(mismatched, 3u) << c.name;
  }
}

// A translucent, lit sphere inside the volume: every ray through it meets
// two surfaces; four layers cover them, so the fast renderers composite
// what the reference does.
TEST(Meshes, TranslucentSphereMatchesTheReferenceWhenLayersCoverEverySurface) {
  FrameRequest r = baseRequest();
  r.meshes.push_back(meshAt(sphere(), {12, 11, 20}, {1.0f, 0.9f, 0.2f}, 0.45f, true));
  r.meshes.push_back(meshAt(smallSphere(), {15, 8, 14}, {0.2f, 0.4f, 1.0f}, 0.5f, true));
  r.view.peelLayers = 4;
  const Image reference = CpuRenderer().render(r);
  expectMatches("mesh-translucent-raycaster", reference, rayCaster().render(r), 12, 0.2);
  expectWithinTolerance("mesh-translucent-gl", reference, test::glRenderer().render(r));
}

// Depth cueing and the three multi-channel modes hold with meshes.
TEST(Meshes, ModesAndDepthCueHoldWithMeshes) {
  for (RenderMode mode : {RenderMode::Layered, RenderMode::DepthSorted, RenderMode::Composite}) {
    FrameRequest r = baseRequest();
    r.view.mode = mode;
    r.view.depthCue = true;
    r.channels[1].settings.mip = mode == RenderMode::Composite;
    r.meshes.push_back(meshAt(sphere(), {12, 11, 20}, {1.0f, 0.9f, 0.2f}, 0.5f, true));
    const Image reference = CpuRenderer().render(r);
    const std::string name = "mesh-mode-" + std::to_string(static_cast<int>(mode));
    expectMatches((name + "-raycaster").c_str(), reference, rayCaster().render(r), 12, 0.2);
    expectWithinTolerance((name + "-gl").c_str(), reference, test::glRenderer().render(r));
  }
}

// With one layer only the nearest surface is drawn, and the volume behind
// it is still marched: the picture differs from four layers exactly where
// a ray meets two surfaces or more.
TEST(Meshes, OneLayerDiffersFromFourOnlyWhereSurfacesOverlap) {
  FrameRequest r = baseRequest();
  for (RenderChannel& c : r.channels)
    c.settings.alpha = 0.05f;  // the back surface shows through
  r.meshes.push_back(meshAt(sphere(), {12, 11, 20}, {1.0f, 0.9f, 0.2f}, 0.45f, true));
  const SurfaceLayers layers = surfaceCounts(r);
  struct Case {
    const char* name;
    Renderer* renderer;
  };
  const Case cases[] = {{"ray caster", &rayCaster()}, {"gl", &test::glRenderer()}};
  for (const Case& c : cases) {
    r.view.peelLayers = 1;
    const Image one = c.renderer->render(r);
    r.view.peelLayers = 4;
    const Image four = c.renderer->render(r);
    std::size_t overlapping = 0, differing = 0, changedElsewhere = 0;
    for (std::size_t i = 0; i < r.width * r.height; ++i) {
      int d = 0;
      for (int k = 0; k < 3; ++k)
        d = std::max(d, std::abs(one.rgba[i * 4 + k] - four.rgba[i * 4 + k]));
      if (layers.count[i] >= 2) {
        ++overlapping;
        differing += d > 0 ? 1 : 0;
      } else {
        changedElsewhere += d > 0 ? 1 : 0;
      }
    }
    EXPECT_GT(overlapping, 200u) << c.name;
    EXPECT_GE(static_cast<double>(differing), 0.9 * static_cast<double>(overlapping)) << c.name;
    EXPECT_LE(changedElsewhere, 2u) << c.name;
  }
}

// Moving the mesh by 8 µm along x moves its picture by 8 µm of the frame:
// in an orthographic view from +z, 8 µm / (µm per pixel) pixels to the
// right.
TEST(Meshes, TransformMovesThePicture) {
  FrameRequest r = baseRequest();
  r.view.camera.rotation = {0, 0, 0};
  r.view.camera.projection = Projection::Orthographic;
  auto centroid = [&](glm::vec3 centre) {
    r.meshes = {meshAt(smallSphere(), centre, {1, 1, 1}, 1.0f, false)};
    const SurfaceLayers layers = surfaceCounts(r);
    double sx = 0, sy = 0, n = 0;
    for (std::size_t y = 0; y < r.height; ++y)
      for (std::size_t x = 0; x < r.width; ++x)
        if (layers.countAt(x, y) > 0) {
          sx += static_cast<double>(x);
          sy += static_cast<double>(y);
          n += 1;
        }
    if (std::getenv("FLUXEL_DUMP")) {
      for (std::size_t y = 0; y < r.height; ++y) {
        std::string row;
        for (std::size_t x = 0; x < r.width; ++x)
          row += layers.countAt(x, y) ? '#' : '.';
        std::printf("%s\n", row.c_str());
      }
    }
    return glm::dvec3(sx / n, sy / n, n);
  };
  const glm::dvec3 a = centroid({8, 11, 20}), b = centroid({16, 11, 20});
  // Zoom 1 fits the volume's bounding sphere across the frame's height.
  const RayGeometry geo = makeRayGeometry(r);
  const double pixelsPerMicron = static_cast<double>(r.height) / (2.0 * glm::length(geo.halfSize));
  EXPECT_NEAR(b.x - a.x, 8.0 * pixelsPerMicron, 0.25);
  EXPECT_NEAR(b.y - a.y, 0.0, 0.25);
  EXPECT_NEAR(a.z, b.z, 2.0);  // the same size

  // The mesh's own matrix: rotate and scale about its centre.
  MeshSettings s;
  s.scale = {2.0f, 1.0f, 1.0f};
  s.rotate = {0.0f, 0.0f, 90.0f};
  const glm::mat4 m = meshToWorld(s, MeshBounds{{0, 0, 0}, {2, 2, 2}}, glm::vec3(0.0f));
  const glm::vec3 p = glm::vec3(m * glm::vec4(2, 1, 1, 1));  // 1 µm right of the centre
  EXPECT_NEAR(p.x, 1.0f, 1e-5f);
  EXPECT_NEAR(p.y, 3.0f, 1e-5f);  // scaled to 2 µm, then turned to +y
  s = {};
  s.flip = MeshFlip::Y;
  const glm::vec3 q = glm::vec3(
      meshToWorld(s, MeshBounds{{0, 0, 0}, {2, 2, 2}}, glm::vec3(5, 5, 5)) * glm::vec4(1, 1, 1, 1));
  EXPECT_NEAR(q.y, 9.0f, 1e-5f);  // mirrored about y = 5
}

// A drag on the screen moves a mesh with the mouse: its picture follows the
// drag by the same pixels, whatever the camera.
TEST(Meshes, ScreenDragMovesTheMeshUnderTheMouse) {
  for (Projection projection : {Projection::Perspective, Projection::Orthographic}) {
    FrameRequest r = baseRequest();
    r.view.camera.projection = projection;
    r.view.camera.rotation = {30, 50, -20};
    r.view.camera.zoom = 1.4f;
    const glm::vec3 centre(12, 11, 20);
    const glm::vec3 move = screenDragToWorld(r, centre, 6.0f, -4.0f);
    const RayGeometry geo = makeRayGeometry(r);
    auto screen = [&](glm::vec3 w) {
      const glm::vec4 c = geo.viewProjection * worldToRay(r) * glm::vec4(w, 1.0f);
      return glm::vec2((c.x / c.w + 1.0f) * 0.5f * static_cast<float>(r.width),
                       (1.0f - c.y / c.w) * 0.5f * static_cast<float>(r.height));
    };
    const glm::vec2 d = screen(centre + move) - screen(centre);
    EXPECT_NEAR(d.x, 6.0f, 1e-3f);
    EXPECT_NEAR(d.y, -4.0f, 1e-3f);
  }
}

// Tiles of a frame (FrameRequest::region, as the viewer refines at rest)
// hold exactly the whole frame's pixels, meshes included.
TEST(Meshes, TilesHoldTheWholeFramesPixels) {
  FrameRequest r = baseRequest();
  r.jitter = true;
  r.meshes.push_back(meshAt(sphere(), {12, 11, 20}, {1.0f, 0.9f, 0.2f}, 0.45f, true));
  r.meshes.push_back(meshAt(smallSphere(), {15, 8, 14}, {0.2f, 0.4f, 1.0f}, 1.0f, true));
  for (Renderer* renderer :
       {static_cast<Renderer*>(&rayCaster()), static_cast<Renderer*>(&test::glRenderer())}) {
    const Image whole = renderer->render(r);
    FrameRequest tile = r;
    tile.region = {20, 12, 33, 29};
    const Image part = renderer->render(tile);
    std::size_t differing = 0;
    for (std::size_t y = 0; y < tile.region.height; ++y)
      for (std::size_t x = 0; x < tile.region.width; ++x)
        for (int k = 0; k < 3; ++k)
          differing += part.pixel(x, y)[k] != whole.pixel(x + 20, y + 12)[k] ? 1 : 0;
    EXPECT_EQ(differing, 0u);
  }
}

// A mesh outside the volume's box is drawn, and the camera frames both.
TEST(Meshes, MeshOutsideTheVolumeIsFramedWithIt) {
  FrameRequest r = baseRequest();
  r.view.camera.rotation = {0, 0, 0};
  r.meshes.push_back(meshAt(smallSphere(), {45, 11, 20}, {1, 1, 1}, 1.0f, false));
  const SurfaceLayers layers = surfaceCounts(r);
  std::size_t covered = 0, onBorder = 0;
  for (std::size_t y = 0; y < r.height; ++y)
    for (std::size_t x = 0; x < r.width; ++x)
      if (layers.countAt(x, y) > 0) {
        ++covered;
        onBorder += (x == 0 || y == 0 || x + 1 == r.width || y + 1 == r.height) ? 1 : 0;
      }
  EXPECT_GT(covered, 20u);
  EXPECT_EQ(onBorder, 0u);
  const Image reference = CpuRenderer().render(r);
  expectMatches("mesh-outside-raycaster", reference, rayCaster().render(r), 12, 0.2);

  // Held framing: the box framed before the mesh moved keeps the camera
  // still while it moves (a viewer's drag); the volume's picture stays.
  FrameRequest alone = baseRequest();
  alone.view.camera.rotation = {0, 0, 0};
  FrameRequest held = r;
  held.framing = framedBox(alone);
  EXPECT_EQ(makeRayGeometry(held).viewProjection, makeRayGeometry(alone).viewProjection);
  const MeshBounds box = framedBox(r);
  EXPECT_GT(box.max.x, 48.0f);  // the mesh's far side, beyond the volume
  EXPECT_NEAR(box.min.x, -0.25f, 1e-4f);
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

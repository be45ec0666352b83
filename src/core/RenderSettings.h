#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

namespace fluxel {

// Per-channel look: the paper's transfer function, colour and shading. All
// intensities are normalized to [0, 1] over the channel's display range
// (see docs/transfer-function.md for the exact definition).
// Culling: a channel's voxels inside (or outside) one of its dataset's
// regions are not drawn, as if they were zero (core/Project.h, ProjectRegion).
enum class CullMode : std::uint8_t { None, Inside, Outside };

struct ChannelSettings {
  bool visible = true;
  glm::vec3 color{1.0f, 1.0f, 1.0f};
  float luminance = 1.0f;   // brightness multiplier of the colour
  float alpha = 0.8f;       // opacity at the peak of the tent
  float gamma = 1.0f;       // t ← t^(1/gamma)
  float offset = 1.0f;      // intensity of the tent's peak, in [low, high]
  float low = 0.1f;         // intensities below contribute nothing
  float high = 1.0f;        // intensities above contribute nothing
  float boundary = 0.0f;    // gradient-magnitude cut-off; 0 keeps everything
  float sampleRate = 1.0f;  // samples per voxel along the ray
  bool shading = true;
  float ambient = 0.4f, diffuse = 0.7f, specular = 0.3f, shininess = 20.0f;
  bool mip = false;  // maximum intensity projection instead of compositing
  // Display range in voxel units: the value mapped to 0 and to 1.
  float rangeMin = 0.0f, rangeMax = 255.0f;
  // A time series: each time point's own auto levels set the display range
  // while it is drawn, instead of rangeMin and rangeMax.
  bool levelsPerTimePoint = false;
  // Voxels inside or outside region `cullRegion` (an index into the
  // dataset's regions) are drawn as if they were zero; the data stay.
  CullMode cull = CullMode::None;
  std::size_t cullRegion = 0;
};

enum class RenderMode : std::uint8_t { Layered, DepthSorted, Composite };
enum class Projection : std::uint8_t { Perspective, Orthographic };

// Camera looking at the volume's centre. Rotation angles are degrees about
// the x, y and z axes, applied in that order; zoom 1 fits the volume in view.
struct CameraSettings {
  Projection projection = Projection::Perspective;
  glm::vec3 rotation{0.0f, 0.0f, 0.0f};
  float zoom = 1.0f;
  float panX = 0.0f, panY = 0.0f;  // in units of the view height
  float fieldOfView = 30.0f;       // vertical, degrees (perspective only)
};

// How one view draws its channels.
struct ViewSettings {
  RenderMode mode = RenderMode::DepthSorted;
  glm::vec3 background{0.0f, 0.0f, 0.0f};
  bool depthCue = false;
  float depthCueScale = 0.6f;  // V_scale of the paper's formula
  // Layered mode: channel indices from bottom to top; empty = 0, 1, 2, ...
  std::vector<std::size_t> layerOrder;
  CameraSettings camera;
  // Overlays drawn over the picture (render/Overlays.h).
  bool scaleBar = false;
  bool axes = false;
  bool boundingBox = false;
  // Mesh surfaces composited with the volume along each ray: the nearest
  // `peelLayers` of them, in depth order (docs/rendering.md, Meshes).
  int peelLayers = 4;
};

// A mesh's look and its transform. The transform maps the mesh's own
// coordinates (µm, the scene's world frame) about the centre c of its
// bounds: p' = c + translate + R · (scale ⊙ (flip(p) − c)), R rotating by
// `rotate` degrees about x, then y, then z. `flip` mirrors one axis about
// the centre of the view's data box first, for tools whose axis runs the
// other way (core/Mesh.h, meshToWorld).
enum class MeshFlip : std::uint8_t { None, X, Y, Z };
struct MeshSettings {
  bool visible = true;
  glm::vec3 color{0.9f, 0.75f, 0.3f};
  float opacity = 1.0f;
  bool lighting = true;
  glm::vec3 translate{0.0f};
  glm::vec3 rotate{0.0f};
  glm::vec3 scale{1.0f};
  MeshFlip flip = MeshFlip::None;
};

// The layers from bottom to top, each of `channels` once: those a layer
// order lists (valid and first mentions only), then the rest by index.
inline std::vector<std::size_t> layerStack(const std::vector<std::size_t>& order,
                                           std::size_t channels) {
  std::vector<std::size_t> stack;
  std::vector<bool> placed(channels, false);
  for (std::size_t c : order) {
    if (c < channels && !placed[c]) {
      stack.push_back(c);
      placed[c] = true;
    }
  }
  for (std::size_t c = 0; c < channels; ++c) {
    if (!placed[c])
      stack.push_back(c);
  }
  return stack;
}

}  // namespace fluxel

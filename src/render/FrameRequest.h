#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "core/Image.h"
#include "core/Mesh.h"
#include "core/RenderSettings.h"
#include "core/Volume.h"

namespace fluxel {

// One channel to draw: its voxels (owned by the caller, alive during the
// call) and its look. All channels of a request share extent and spacing.
//
// A channel may be drawn through a mask: `keep`, an 8-bit volume of the
// same extent, is 0 where the channel's voxels are culled or belong to
// another part of it. Every renderer then draws it exactly as if those
// voxels were 0 (interpolation, gradients and empty-space skipping
// included), from a copy it keeps (render/MaskedVolumes.h); the data stay as
// they are. A channel with regions is drawn as several parts, one per
// region look, sharing `layer`: the view channel they are parts of, what
// layer order counts and what a layered or composite pass draws together.
struct RenderChannel {
  const Volume* volume = nullptr;
  ChannelSettings settings;
  const Volume* keep = nullptr;  // owned by the caller, alive during the call
  std::ptrdiff_t layer = -1;     // -1: its own, its index in the request
};

// One mesh to draw with the channels: its triangles (owned by the caller,
// alive during the call) in world coordinates (µm), the matrix that places
// them (core/Mesh.h, meshToWorld) and its look.
struct RenderMesh {
  const TriangleMesh* mesh = nullptr;
  // The mesh's own bounds (core/Mesh.h, meshBounds) when the caller keeps
  // them; computed otherwise (a pass over the vertices each frame).
  std::optional<MeshBounds> bounds;
  glm::mat4 toWorld{1.0f};
  glm::vec3 color{1.0f};
  float opacity = 1.0f;
  bool lighting = true;
};

// Everything a renderer needs for one frame: the narrow interface between
// the model and the GL or CPU implementation.
struct FrameRequest {
  std::vector<RenderChannel> channels;
  // Where the channels' voxel 0 has its centre in the world frame: what
  // places the meshes (world coordinates) against the voxels.
  glm::vec3 gridOrigin{0.0f};
  std::vector<RenderMesh> meshes;  // drawn with the volume in depth order
  // The box (world coordinates) the camera frames instead of the volume's
  // box and the meshes' (render/MeshScene.h, framedBox): a viewer holds it
  // while a mesh is dragged, so that the view stays still under the mouse.
  std::optional<MeshBounds> framing;
  // The box (world coordinates) of all of the data where the channels hold
  // a part of it (a box of a pyramid's level, Dataset::levelBox): framed,
  // and drawn as the bounding box, instead of the channels' own box.
  std::optional<MeshBounds> dataBox;
  ViewSettings view;
  std::size_t width = 512, height = 512;
  // Jittered ray starts avoid wood-grain artefacts; without jitter every ray
  // samples at the centre of each step (voxel centres on axis-aligned views).
  bool jitter = true;
  std::uint32_t frameIndex = 0;  // varies the jitter pattern between frames
  // Multiplies every channel's sample rate (below 1 while interacting).
  float sampleRateScale = 1.0f;
  // The length (world units) opacity is measured against: a channel's
  // alpha is what one step of that length takes. 0: the finest voxel axis
  // of the volumes drawn. A coarser level of a pyramid is drawn against its
  // finest level's, so that it looks like the finest (Dataset::finestSpacing).
  float opacitySpacing = 0.0f;
  // Draw only this rectangle of the width × height frame (in pixels, y
  // down): the image returned is the rectangle, with exactly the pixels the
  // whole frame has there. Empty (the default) draws the whole frame. Lets
  // a viewer refine a frame tile by tile between events.
  struct Region {
    std::size_t x = 0, y = 0, width = 0, height = 0;
  } region;
  // A point to mark with a small crosshair along the data's axes, in voxel
  // coordinates of the channels' grid (the viewer's slice point); drawn
  // with the overlays (render/Overlays.h).
  std::optional<glm::vec3> marker;
};

// The part of the frame a request draws: its region, or the whole frame.
FrameRequest::Region drawnRegion(const FrameRequest& request);

class MaskedVolumes;

class Renderer {
 public:
  virtual ~Renderer() = default;
  // The frame with the view's overlays (scale bar, axes, bounding box) on
  // it. Throws Error(InvalidArgument) for an empty or inconsistent request.
  Image render(const FrameRequest& request);

 protected:
  // The volume alone: what each renderer implements.
  virtual Image draw(const FrameRequest& request) = 0;

 private:
  std::shared_ptr<MaskedVolumes> masked_;  // made on the first masked frame
};

// The layer channel `c` of the request draws in: its `layer`, or its index.
std::size_t channelLayer(const FrameRequest& request, std::size_t c);

}  // namespace fluxel

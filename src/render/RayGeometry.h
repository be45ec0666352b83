#pragma once

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "render/FrameRequest.h"

namespace fluxel {

// Camera and volume placement for one frame, shared by the renderers.
// World space is physical (spacing applied), centred on the volume; the
// camera looks at the centre of what it frames: the volume and the meshes. Voxel
// x runs along world +x, voxel y along world -y and voxel z along world -z,
// so the default +z view shows slice 0 in front, oriented as in Fiji.
struct RayGeometry {
  glm::mat4 view{1.0f};
  glm::mat4 viewProjection{1.0f};
  glm::mat4 inverseViewProjection{1.0f};
  glm::vec3 halfSize{0.5f};  // half the volume's physical size
  glm::vec3 extent{1.0f};    // voxels along x, y, z
  glm::vec3 spacing{1.0f};
  float minSpacing = 1.0f;                    // one step per voxel of the finest axis
  float opacitySpacing = 1.0f;                // Δs₀: alpha is per step of this length
  float depthFront = 0.0f, depthBack = 1.0f;  // view-space depth range of the volume
};

RayGeometry makeRayGeometry(const FrameRequest& request);
// The data's box in the ray world: the channels' own box, or the request's
// dataBox (all of the data, where the channels hold a part).
void dataRayBox(const FrameRequest& request, glm::vec3& lo, glm::vec3& hi);

// Validates that a request has channels of one extent and spacing, a non-zero
// image size and sane settings; throws Error(InvalidArgument) otherwise.
void checkRequest(const FrameRequest& request);

// The camera's rotation from its angles (degrees about x, then y, then z:
// Rz · Ry · Rx), and the angles of a rotation (x and z in (-180, 180], y in
// [-90, 90]) such that cameraRotation(rotationAngles(R)) == R.
glm::mat4 cameraRotation(const glm::vec3& degrees);
glm::vec3 rotationAngles(const glm::mat4& rotation);

// The rotation after a trackball drag of (dx, dy) on the screen (x right,
// y down), turning the volume about the screen axis perpendicular to the
// drag by `degrees`: what is in front follows the mouse, whatever the
// current orientation.
glm::vec3 trackballRotation(const glm::vec3& degrees, float dx, float dy, float angleDegrees);

// Rotation angles (degrees) that look at the volume from +x, -x, +y, -y, +z
// or -z; nullopt-like false return for an unknown name.
bool viewPresetRotation(const char* name, glm::vec3& rotation);

}  // namespace fluxel

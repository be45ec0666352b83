#include "render/RayGeometry.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include <glm/gtc/matrix_transform.hpp>

#include "core/Error.h"
#include "render/MeshScene.h"

namespace fluxel {

void checkRequest(const FrameRequest& request) {
  if (request.width == 0 || request.height == 0 || request.width > 16384 ||
      request.height > 16384) {
    throw Error(ErrorCode::InvalidArgument, "image size must be between 1 and 16384 pixels");
  }
  const FrameRequest::Region& r = request.region;
  if (r.width != 0 || r.height != 0) {
    if (r.width == 0 || r.height == 0 || r.x >= request.width || r.y >= request.height ||
        r.width > request.width - r.x || r.height > request.height - r.y) {
      throw Error(ErrorCode::InvalidArgument, "the region to draw is not inside the frame");
    }
  }
  if (request.channels.empty())
    throw Error(ErrorCode::InvalidArgument, "nothing to render");
  const Volume* first = request.channels[0].volume;
  for (const RenderChannel& c : request.channels) {
    if (!c.volume || c.volume->empty()) {
      throw Error(ErrorCode::InvalidArgument, "a channel has no voxels");
    }
    if (c.volume->extent() != first->extent() || c.volume->spacing() != first->spacing()) {
      throw Error(ErrorCode::InvalidArgument, "channels of one view must share size and spacing");
    }
    if (!(c.settings.rangeMax > c.settings.rangeMin)) {
      throw Error(ErrorCode::InvalidArgument, "a channel's display range is empty");
    }
  }
}

FrameRequest::Region drawnRegion(const FrameRequest& request) {
  if (request.region.width == 0 || request.region.height == 0)
    return {0, 0, request.width, request.height};
  return request.region;
}

glm::mat4 cameraRotation(const glm::vec3& degrees) {
  glm::mat4 rotation(1.0f);
  rotation = glm::rotate(rotation, glm::radians(degrees.z), glm::vec3(0, 0, 1));
  rotation = glm::rotate(rotation, glm::radians(degrees.y), glm::vec3(0, 1, 0));
  rotation = glm::rotate(rotation, glm::radians(degrees.x), glm::vec3(1, 0, 0));
  return rotation;
}

glm::vec3 rotationAngles(const glm::mat4& r) {
  // R = Rz(c) Ry(b) Rx(a): R[0][2] (column 0, row 2) is -sin b.
  const float b = std::asin(std::clamp(-r[0][2], -1.0f, 1.0f));
  float a = 0.0f, c = 0.0f;
  if (std::abs(r[0][2]) < 0.99999f) {
    a = std::atan2(r[1][2], r[2][2]);
    c = std::atan2(r[0][1], r[0][0]);
  } else {
    // Looking straight along ±y: only a - c (or a + c) is defined; put it in a.
    a = std::atan2(-r[2][1], r[1][1]);
  }
  return glm::degrees(glm::vec3(a, b, c));
}

glm::vec3 trackballRotation(const glm::vec3& degrees, float dx, float dy, float angleDegrees) {
  const float length = std::sqrt(dx * dx + dy * dy);
  if (length <= 0.0f || angleDegrees == 0.0f)
    return degrees;
  // Screen x right and y up are view-space axes; a drag right turns about
  // +y, a drag down about +x, applied after (in front of) the current turn.
  const glm::vec3 axis(dy / length, dx / length, 0.0f);
  const glm::mat4 turn = glm::rotate(glm::mat4(1.0f), glm::radians(angleDegrees), axis);
  return rotationAngles(turn * cameraRotation(degrees));
}

namespace {

// A box of world coordinates in the ray world (whose axes are the world's,
// y and z reversed).
void worldBoxToRay(const FrameRequest& request, const MeshBounds& box, glm::vec3& lo,
                   glm::vec3& hi) {
  const glm::mat4 toRay = worldToRay(request);
  const glm::vec3 a = glm::vec3(toRay * glm::vec4(box.min, 1.0f));
  const glm::vec3 b = glm::vec3(toRay * glm::vec4(box.max, 1.0f));
  lo = glm::min(a, b);
  hi = glm::max(a, b);
}

}  // namespace

void dataRayBox(const FrameRequest& request, glm::vec3& lo, glm::vec3& hi) {
  const Volume& v = *request.channels.at(0).volume;
  hi = 0.5f * glm::vec3(v.extent().x, v.extent().y, v.extent().z) * glm::vec3(v.spacing());
  lo = -hi;
  if (request.dataBox)
    worldBoxToRay(request, *request.dataBox, lo, hi);
}

RayGeometry makeRayGeometry(const FrameRequest& request) {
  const Volume& v = *request.channels.at(0).volume;
  RayGeometry g;
  g.extent = glm::vec3(v.extent().x, v.extent().y, v.extent().z);
  g.spacing = glm::vec3(v.spacing());
  g.halfSize = 0.5f * g.extent * g.spacing;
  g.minSpacing = std::min({g.spacing.x, g.spacing.y, g.spacing.z});
  g.opacitySpacing = request.opacitySpacing > 0.0f ? request.opacitySpacing : g.minSpacing;

  const CameraSettings& cam = request.view.camera;
  // The camera frames the data's box and every mesh, outside it or not.
  glm::vec3 lo, hi, meshLo, meshHi;
  dataRayBox(request, lo, hi);
  if (request.framing) {
    worldBoxToRay(request, *request.framing, lo, hi);
  } else if (meshRayBounds(request, meshLo, meshHi)) {
    lo = glm::min(lo, meshLo);
    hi = glm::max(hi, meshHi);
  }
  const glm::vec3 centre = 0.5f * (lo + hi);
  const float radius = glm::length(0.5f * (hi - lo));
  const float aspect = static_cast<float>(request.width) / static_cast<float>(request.height);
  const float zoom = std::max(cam.zoom, 1e-3f);
  const bool ortho = cam.projection == Projection::Orthographic;
  const float halfFov = glm::radians(std::clamp(cam.fieldOfView, 1.0f, 120.0f)) * 0.5f;
  // The camera stands where the bounding sphere just fits the field of view;
  // zoom narrows the view rather than moving the camera, so the depth range
  // (and with it depth cueing) does not change with zoom.
  const float distance = ortho ? 3.0f * radius : radius / std::sin(halfFov);
  // Zoom 1 fits the bounding sphere in both directions: across the height of
  // a landscape frame, across the width of a portrait one.
  const float fit = aspect < 1.0f ? 1.0f / aspect : 1.0f;
  const float halfHeight = fit * (ortho ? radius / zoom : distance * std::tan(halfFov) / zoom);

  const glm::mat4 rotation = cameraRotation(cam.rotation);
  const glm::vec3 pan(-2.0f * cam.panX * halfHeight, -2.0f * cam.panY * halfHeight, -distance);
  g.view =
      glm::translate(glm::mat4(1.0f), pan) * rotation * glm::translate(glm::mat4(1.0f), -centre);

  const float nearPlane = std::max(distance - 1.5f * radius, 1e-3f * radius);
  const float farPlane = distance + 1.5f * radius;
  const glm::mat4 projection =
      ortho ? glm::ortho(-halfHeight * aspect, halfHeight * aspect, -halfHeight, halfHeight,
                         nearPlane, farPlane)
            : glm::frustum(-halfHeight * aspect * nearPlane / distance,
                           halfHeight * aspect * nearPlane / distance,
                           -halfHeight * nearPlane / distance, halfHeight * nearPlane / distance,
                           nearPlane, farPlane);
  g.viewProjection = projection * g.view;
  g.inverseViewProjection = glm::inverse(g.viewProjection);
  g.depthFront = distance - radius;
  g.depthBack = distance + radius;
  return g;
}

bool viewPresetRotation(const char* name, glm::vec3& rotation) {
  struct Preset {
    const char* name;
    glm::vec3 rotation;
  };
  static const Preset presets[] = {{"+z", {0, 0, 0}},  {"-z", {0, 180, 0}}, {"+x", {0, -90, 0}},
                                   {"-x", {0, 90, 0}}, {"+y", {90, 0, 0}},  {"-y", {-90, 0, 0}}};
  for (const Preset& p : presets) {
    if (std::strcmp(p.name, name) == 0) {
      rotation = p.rotation;
      return true;
    }
  }
  return false;
}

}  // namespace fluxel

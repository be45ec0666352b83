#pragma once

#include <cmath>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

// Geometry shared by the two halves of process/Voxelize.h.
namespace fluxel::voxelize_detail {

// The signed solid angle of triangle (a, b, c) seen from the origin, in
// steradians: positive when the triangle runs counter-clockwise seen from
// the origin's side opposite its normal, i.e. when the origin lies behind
// an outward-facing triangle. Van Oosterom and Strackee's closed form,
// tan(Ω / 2) = a · (b × c) / (|a||b||c| + (a · b)|c| + (b · c)|a| + (c · a)|b|).
inline double solidAngle(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
  const double la = glm::length(a), lb = glm::length(b), lc = glm::length(c);
  const double det = glm::dot(a, glm::cross(b, c));
  const double den = la * lb * lc + glm::dot(a, b) * lc + glm::dot(b, c) * la + glm::dot(c, a) * lb;
  return 2.0 * std::atan2(det, den);
}

}  // namespace fluxel::voxelize_detail

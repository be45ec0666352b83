#pragma once

// The gradient of one row, shared by gradientMagnitude and the 2D histogram
// (process-internal).

#include <cmath>
#include <cstddef>

#include <glm/vec3.hpp>

#include "core/Volume.h"

namespace fluxel::gradient {

// d/di of f along one axis at index i of n, where p points at f(i) and f(i ± 1)
// are p[±stride]: central differences (f(i+1) − f(i−1)) / (2h) inside,
// one-sided at the two ends, 0 when the axis has one voxel. The same
// operations in the same order as numpy.gradient(f, h) (edge_order=1), so
// the values agree to the bit.
template <typename T>
inline double derivative(const T* p, std::ptrdiff_t stride, std::size_t i, std::size_t n,
                         double h) {
  if (n < 2)
    return 0.0;
  if (i == 0)
    return (static_cast<double>(p[stride]) - static_cast<double>(p[0])) / h;
  if (i == n - 1)
    return (static_cast<double>(p[0]) - static_cast<double>(p[-stride])) / h;
  return (static_cast<double>(p[stride]) - static_cast<double>(p[-stride])) / (2.0 * h);
}

// |∇v| for row (y, z) of `data` (extent e, spacing s) into out[0..e.x), in
// value units per unit of spacing: sqrt(gx·gx + gy·gy + gz·gz), in double.
template <typename T>
inline void magnitudeRow(const T* data, const Extent& e, const glm::dvec3& s, std::size_t y,
                         std::size_t z, double* out) {
  const auto sy = static_cast<std::ptrdiff_t>(e.x);
  const auto sz = static_cast<std::ptrdiff_t>(e.x * e.y);
  const T* row = data + (z * e.y + y) * e.x;
  for (std::size_t x = 0; x < e.x; ++x) {
    const double gx = derivative(row + x, 1, x, e.x, s.x);
    const double gy = derivative(row + x, sy, y, e.y, s.y);
    const double gz = derivative(row + x, sz, z, e.z, s.z);
    out[x] = std::sqrt(gx * gx + gy * gy + gz * gz);
  }
}

}  // namespace fluxel::gradient

#pragma once

// The gradient of one row, shared by gradientMagnitude and the 2D histogram
// (process-internal).

#include <cmath>
#include <cstddef>

#include <glm/vec3.hpp>

#include "core/Volume.h"

namespace fluxel::gradient {

// The difference that applies at index i of an axis of n voxels, where the
// neighbours of p[0] along the axis are p[±stride]: central differences
// (f(i+1) − f(i−1)) / (2h) inside, one-sided at the two ends, none when the
// axis has one voxel. These are numpy.gradient's operations (edge_order=1)
// in its order, so the values agree to the bit.
struct AxisDifference {
  std::ptrdiff_t plus = 0, minus = 0;
  double divisor = 1.0;
  bool none = false;

  AxisDifference(std::size_t i, std::size_t n, double h, std::ptrdiff_t stride) {
    if (n < 2) {
      none = true;
    } else if (i == 0) {
      plus = stride;
      divisor = h;
    } else if (i == n - 1) {
      minus = -stride;
      divisor = h;
    } else {
      plus = stride;
      minus = -stride;
      divisor = 2.0 * h;
    }
  }

  template <typename T>
  double at(const T* p) const {
    return none ? 0.0 : (static_cast<double>(p[plus]) - static_cast<double>(p[minus])) / divisor;
  }
};

// |∇v| for row (y, z) of `data` (extent e, spacing s) into out[0..e.x), in
// value units per unit of spacing: sqrt(gx·gx + gy·gy + gz·gz), in double.
// y and z are the same along the row, so their difference is chosen once.
template <typename T>
inline void magnitudeRow(const T* data, const Extent& e, const glm::dvec3& s, std::size_t y,
                         std::size_t z, double* out) {
  const T* row = data + (z * e.y + y) * e.x;
  const AxisDifference dy(y, e.y, s.y, static_cast<std::ptrdiff_t>(e.x));
  const AxisDifference dz(z, e.z, s.z, static_cast<std::ptrdiff_t>(e.x * e.y));
  const auto magnitude = [&](std::size_t x, const AxisDifference& dx) {
    const double gx = dx.at(row + x), gy = dy.at(row + x), gz = dz.at(row + x);
    out[x] = std::sqrt(gx * gx + gy * gy + gz * gz);
  };
  if (e.x < 2) {
    if (e.x == 1)
      magnitude(0, AxisDifference(0, 1, s.x, 1));
    return;
  }
  magnitude(0, AxisDifference(0, e.x, s.x, 1));
  const AxisDifference inside(1, 3, s.x, 1);
  for (std::size_t x = 1; x + 1 < e.x; ++x)
    magnitude(x, inside);
  magnitude(e.x - 1, AxisDifference(e.x - 1, e.x, s.x, 1));
}

}  // namespace fluxel::gradient

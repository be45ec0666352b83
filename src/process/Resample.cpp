#include "process/Resample.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <glm/mat3x3.hpp>

#include "core/Parallel.h"
#include "process/Histogram.h"

namespace fluxel {

namespace {

template <typename T>
T fromDouble(double v) {
  if constexpr (std::is_floating_point_v<T>) {
    return static_cast<T>(v);
  } else {
    return static_cast<T>(
        std::clamp(std::round(v), 0.0, static_cast<double>(std::numeric_limits<T>::max())));
  }
}

// The grid's point (i, j, k) maps to `origin + i·dx + j·dy + k·dz` in the
// source's voxel coordinates.
struct Mapping {
  glm::dvec3 origin, dx, dy, dz;
};

// True when every grid point is a source voxel centre: the offset along
// each axis is a whole number of voxels (returned), the steps one voxel.
bool wholeVoxels(const Mapping& m, glm::ivec3& shift) {
  constexpr double kEps = 1e-6;
  const glm::dvec3 one[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const glm::dvec3 steps[3] = {m.dx, m.dy, m.dz};
  for (int a = 0; a < 3; ++a) {
    const glm::dvec3 d = steps[a] - one[a];
    if (std::abs(d.x) > kEps || std::abs(d.y) > kEps || std::abs(d.z) > kEps)
      return false;
  }
  const glm::dvec3 r = glm::round(m.origin);
  if (glm::any(glm::greaterThan(glm::abs(m.origin - r), glm::dvec3(kEps))))
    return false;
  shift = glm::ivec3(r);
  return true;
}

template <typename T>
void fill(const Volume& source, Volume& out, const Mapping& m, T outside, unsigned threads) {
  const Extent se = source.extent(), oe = out.extent();
  const std::span<const T> in = source.voxels<T>();
  const std::span<T> dst = out.voxels<T>();
  const auto sx = static_cast<std::ptrdiff_t>(se.x), sy = static_cast<std::ptrdiff_t>(se.y),
             sz = static_cast<std::ptrdiff_t>(se.z);
  glm::ivec3 shift;
  if (wholeVoxels(m, shift)) {
    parallelFor(0, oe.z, threads, [&](std::size_t k) {
      for (std::size_t j = 0; j < oe.y; ++j) {
        T* row = &dst[(k * oe.y + j) * oe.x];
        const std::ptrdiff_t y = static_cast<std::ptrdiff_t>(j) + shift.y;
        const std::ptrdiff_t z = static_cast<std::ptrdiff_t>(k) + shift.z;
        if (y < 0 || y >= sy || z < 0 || z >= sz) {
          std::fill(row, row + oe.x, outside);
          continue;
        }
        const T* src = &in[static_cast<std::size_t>((z * sy + y) * sx)];
        for (std::size_t i = 0; i < oe.x; ++i) {
          const std::ptrdiff_t x = static_cast<std::ptrdiff_t>(i) + shift.x;
          row[i] = x >= 0 && x < sx ? src[x] : outside;
        }
      }
    });
    return;
  }
  const glm::dvec3 low(-0.5), high(glm::dvec3(static_cast<double>(se.x), static_cast<double>(se.y),
                                              static_cast<double>(se.z)) -
                                   0.5);
  auto at = [&](std::ptrdiff_t x, std::ptrdiff_t y, std::ptrdiff_t z) {
    x = std::clamp<std::ptrdiff_t>(x, 0, sx - 1);
    y = std::clamp<std::ptrdiff_t>(y, 0, sy - 1);
    z = std::clamp<std::ptrdiff_t>(z, 0, sz - 1);
    return static_cast<double>(in[static_cast<std::size_t>((z * sy + y) * sx + x)]);
  };
  // Only the grid points within the source's box need reading: its corners
  // in grid indices bound them (the mapping is affine).
  const glm::dmat3 toGrid = glm::inverse(glm::dmat3(m.dx, m.dy, m.dz));
  glm::dvec3 lo(std::numeric_limits<double>::max()), hi(std::numeric_limits<double>::lowest());
  for (int c = 0; c < 8; ++c) {
    const glm::dvec3 corner(c & 1 ? high.x : low.x, c & 2 ? high.y : low.y, c & 4 ? high.z : low.z);
    const glm::dvec3 g = toGrid * (corner - m.origin);
    lo = glm::min(lo, g);
    hi = glm::max(hi, g);
  }
  auto first = [](double v) { return static_cast<std::size_t>(std::max(0.0, std::floor(v))); };
  auto last = [](double v, std::size_t n) {
    return static_cast<std::size_t>(std::clamp(std::ceil(v) + 1.0, 0.0, static_cast<double>(n)));
  };
  const std::size_t i0 = first(lo.x), i1 = last(hi.x, oe.x), j0 = first(lo.y),
                    j1 = last(hi.y, oe.y), k0 = first(lo.z), k1 = last(hi.z, oe.z);
  parallelFor(0, oe.z, threads, [&](std::size_t k) {
    for (std::size_t j = 0; j < oe.y; ++j) {
      T* row = &dst[(k * oe.y + j) * oe.x];
      if (k < k0 || k >= k1 || j < j0 || j >= j1 || i0 >= i1) {
        std::fill(row, row + oe.x, outside);
        continue;
      }
      std::fill(row, row + i0, outside);
      std::fill(row + i1, row + oe.x, outside);
      const glm::dvec3 start =
          m.origin + m.dy * static_cast<double>(j) + m.dz * static_cast<double>(k);
      for (std::size_t i = i0; i < i1; ++i) {
        const glm::dvec3 p = start + m.dx * static_cast<double>(i);
        if (glm::any(glm::lessThan(p, low)) || glm::any(glm::greaterThan(p, high))) {
          row[i] = outside;
          continue;
        }
        const glm::dvec3 f = glm::floor(p);
        const glm::dvec3 t = p - f;
        const auto x = static_cast<std::ptrdiff_t>(f.x), y = static_cast<std::ptrdiff_t>(f.y),
                   z = static_cast<std::ptrdiff_t>(f.z);
        const double c00 = at(x, y, z) * (1 - t.x) + at(x + 1, y, z) * t.x;
        const double c10 = at(x, y + 1, z) * (1 - t.x) + at(x + 1, y + 1, z) * t.x;
        const double c01 = at(x, y, z + 1) * (1 - t.x) + at(x + 1, y, z + 1) * t.x;
        const double c11 = at(x, y + 1, z + 1) * (1 - t.x) + at(x + 1, y + 1, z + 1) * t.x;
        const double c0 = c00 * (1 - t.y) + c10 * t.y, c1 = c01 * (1 - t.y) + c11 * t.y;
        row[i] = fromDouble<T>(c0 * (1 - t.z) + c1 * t.z);
      }
    }
  });
}

}  // namespace

Volume resample(const Volume& source, const glm::dmat4& worldToVoxel, const WorldGrid& grid,
                unsigned threads) {
  Volume out = Volume::allocate(source.type(), grid.extent);
  out.setSpacing(grid.spacing);
  out.setUnit(source.unit());
  const glm::dvec3 o(worldToVoxel * glm::dvec4(grid.origin, 1.0));
  const Mapping m{o, glm::dvec3(worldToVoxel * glm::dvec4(grid.spacing.x, 0, 0, 0)),
                  glm::dvec3(worldToVoxel * glm::dvec4(0, grid.spacing.y, 0, 0)),
                  glm::dvec3(worldToVoxel * glm::dvec4(0, 0, grid.spacing.z, 0))};
  switch (source.type()) {
    case VoxelType::UInt8:
      fill<std::uint8_t>(source, out, m, 0, threads);
      break;
    case VoxelType::UInt16:
      fill<std::uint16_t>(source, out, m, 0, threads);
      break;
    case VoxelType::Float32:
      fill<float>(source, out, m, static_cast<float>(valueRange(source, threads).min), threads);
      break;
  }
  return out;
}

}  // namespace fluxel

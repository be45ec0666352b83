// The sweep half of process/Voxelize.h: the mesh with its caps crossed with
// every voxel column (rows along x) in exact arithmetic, and the caps'
// solid angles where they could change the decision.
#include "process/Voxelize.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <new>
#include <numbers>
#include <string>

#include <unistd.h>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

#include "core/Error.h"
#include "core/Parallel.h"
#include "process/ParallelAccumulate.h"
#include "process/VoxelizeCaps.h"

namespace fluxel {

namespace {

__extension__ typedef __int128 Int128;

// Column coordinates (y, z in voxels) in fixed point with this many fraction
// bits: products of differences fit 128 bits for coordinates below 2^36.
constexpr int kFraction = 24;
constexpr std::int64_t kOne = std::int64_t{1} << kFraction;
constexpr double kReach = 68719476736.0;  // 2^36 voxels
// Rows of one work item (cells of k × 32 rows).
constexpr std::size_t kRowsPerCell = 32;

struct Vertex {
  double x;           // along the row, in voxels
  std::int64_t y, z;  // fixed point
};

std::int64_t floorDiv(std::int64_t a) {
  return a >> kFraction;
}  // arithmetic shift: floor
std::int64_t ceilDiv(std::int64_t a) {
  return -((-a) >> kFraction);
}

// (b - a) × (q - a) in the (y, z) plane: positive when q is left of a -> b.
Int128 edgeFunction(const Vertex& a, const Vertex& b, std::int64_t qy, std::int64_t qz) {
  return Int128(b.y - a.y) * Int128(qz - a.z) - Int128(b.z - a.z) * Int128(qy - a.y);
}

// Whether the column point q, moved by an infinitesimal (ε, εδ) with
// 0 < δ << 1, lies left of a -> b. The moved point is on no edge's line, so
// each column meets each piece of a closed surface exactly as a point in
// general position would: a column through a shared edge or vertex counts
// once, and triangles seen edge-on (no area across the column) never.
bool leftOf(const Vertex& a, const Vertex& b, std::int64_t qy, std::int64_t qz) {
  const Int128 e = edgeFunction(a, b, qy, qz);
  if (e != 0)
    return e > 0;
  const std::int64_t dy = b.y - a.y, dz = b.z - a.z;
  return dz != 0 ? dz < 0 : dy > 0;
}

bool finite(const glm::dmat4& m) {
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) {
      if (!std::isfinite(m[c][r]))
        return false;
    }
  }
  return true;
}

}  // namespace

Volume voxelize(const MeshInsideTest& test, const glm::dmat4& meshToWorld, const VoxelGrid& grid,
                TaskSpan task) {
  const Extent e = grid.extent;
  if (e.x == 0 || e.y == 0 || e.z == 0)
    throw Error(ErrorCode::InvalidArgument, "mask: the grid has no voxels");
  std::size_t voxels = 0;
  if (__builtin_mul_overflow(e.x, e.y, &voxels) || __builtin_mul_overflow(voxels, e.z, &voxels) ||
      e.x >= (std::size_t{1} << 31) || e.y >= (std::size_t{1} << 31) ||
      e.z >= (std::size_t{1} << 31)) {
    throw Error(ErrorCode::TooLarge, "mask: a grid of " + std::to_string(e.x) + " × " +
                                         std::to_string(e.y) + " × " + std::to_string(e.z) +
                                         " voxels is too large");
  }
  // More bytes than the machine has is refused before asking for them (an
  // allocator may abort rather than fail on a request that large).
  const long pages = sysconf(_SC_PHYS_PAGES), pageSize = sysconf(_SC_PAGE_SIZE);
  if (pages > 0 && pageSize > 0 &&
      voxels / static_cast<std::size_t>(pageSize) >= static_cast<std::size_t>(pages)) {
    throw Error(ErrorCode::TooLarge, "mask: " + std::to_string(e.x) + " × " + std::to_string(e.y) +
                                         " × " + std::to_string(e.z) + " voxels (" +
                                         std::to_string(voxels) +
                                         " bytes) are more than this machine's memory");
  }
  const double gridDet = glm::determinant(glm::dmat3(grid.voxelToWorld));
  const double meshDet = glm::determinant(glm::dmat3(meshToWorld));
  if (!finite(grid.voxelToWorld) || !finite(meshToWorld) || !std::isfinite(gridDet) ||
      !std::isfinite(meshDet) || gridDet == 0.0 || meshDet == 0.0) {
    throw Error(ErrorCode::InvalidArgument,
                "mask: the grid's or the mesh's transform is not finite or not invertible");
  }
  Volume mask;
  try {
    mask = Volume::allocate(VoxelType::UInt8, e);
  } catch (const std::bad_alloc&) {
    throw Error(ErrorCode::TooLarge, "mask: " + std::to_string(e.x) + " × " + std::to_string(e.y) +
                                         " × " + std::to_string(e.z) + " voxels (" +
                                         std::to_string(voxels) + " bytes) do not fit in memory");
  }
  mask.setSpacing({glm::length(glm::dvec3(grid.voxelToWorld[0])),
                   glm::length(glm::dvec3(grid.voxelToWorld[1])),
                   glm::length(glm::dvec3(grid.voxelToWorld[2]))});

  const TaskSpan prepare = task.part(0.0, 0.1), sweep = task.part(0.1, 1.0);
  // The mesh and its caps in voxel coordinates.
  const glm::dmat4 toVoxel = glm::inverse(grid.voxelToWorld) * meshToWorld;
  const auto& positions = test.positions();
  std::vector<Vertex> vertices(positions.size());
  std::atomic<bool> tooFar{false};
  parallelForBlocks(0, positions.size(), 1 << 14, 0, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t i = lo; i < hi; ++i) {
      const glm::dvec3 v = glm::dvec3(toVoxel * glm::dvec4(positions[i], 1.0));
      if (!(std::abs(v.x) < kReach && std::abs(v.y) < kReach && std::abs(v.z) < kReach)) {
        tooFar.store(true, std::memory_order_relaxed);
        continue;
      }
      vertices[i] = {v.x, std::llround(std::ldexp(v.y, kFraction)),
                     std::llround(std::ldexp(v.z, kFraction))};
    }
  });
  if (tooFar)
    throw Error(ErrorCode::InvalidArgument,
                "mask: the mesh reaches beyond 2^36 voxels of the grid (is it in another unit?)");
  prepare.report(0.3);
  prepare.throwIfCancelled();

  // Triangles by cell (slab k, block of rows): those whose footprint holds a
  // column of the cell.
  const auto& triangles = test.triangles();
  const std::size_t rowBlocks = (e.y + kRowsPerCell - 1) / kRowsPerCell;
  const std::size_t cells = e.z * rowBlocks;
  std::vector<std::uint32_t> offsets(cells + 1, 0);
  struct Span {
    std::uint32_t k0, k1, b0, b1;  // inclusive cell ranges, or k0 > k1
  };
  std::vector<Span> spans(triangles.size());
  const auto lastRow = static_cast<std::int64_t>(e.y) - 1,
             lastSlab = static_cast<std::int64_t>(e.z) - 1;
  const double lastX = static_cast<double>(e.x) - 1.0;
  parallelForBlocks(0, triangles.size(), 1 << 14, 0, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t t = lo; t < hi; ++t) {
      const Vertex& a = vertices[triangles[t][0]];
      const Vertex& b = vertices[triangles[t][1]];
      const Vertex& c = vertices[triangles[t][2]];
      Span s{1, 0, 0, 0};
      const std::int64_t j0 = std::max<std::int64_t>(0, ceilDiv(std::min({a.y, b.y, c.y})));
      const std::int64_t j1 = std::min(lastRow, floorDiv(std::max({a.y, b.y, c.y})));
      const std::int64_t k0 = std::max<std::int64_t>(0, ceilDiv(std::min({a.z, b.z, c.z})));
      const std::int64_t k1 = std::min(lastSlab, floorDiv(std::max({a.z, b.z, c.z})));
      // Crossings at x >= the last voxel change no voxel.
      if (j0 <= j1 && k0 <= k1 && std::min({a.x, b.x, c.x}) < lastX &&
          edgeFunction(a, b, c.y, c.z) != 0) {
        s = {static_cast<std::uint32_t>(k0), static_cast<std::uint32_t>(k1),
             static_cast<std::uint32_t>(j0 / static_cast<std::int64_t>(kRowsPerCell)),
             static_cast<std::uint32_t>(j1 / static_cast<std::int64_t>(kRowsPerCell))};
      }
      spans[t] = s;
    }
  });
  std::size_t total = 0;
  for (const Span& s : spans) {
    for (std::uint32_t k = s.k0; k <= s.k1 && s.k0 <= s.k1; ++k) {
      for (std::uint32_t b = s.b0; b <= s.b1; ++b)
        ++offsets[k * rowBlocks + b + 1];
    }
  }
  for (std::size_t c = 0; c < cells; ++c) {
    total += offsets[c + 1];
    if (total >= 0xffffffffu)
      throw Error(ErrorCode::TooLarge, "mask: too many triangle crossings for one mask");
    offsets[c + 1] = static_cast<std::uint32_t>(total);
  }
  std::vector<std::uint32_t> cellTriangles(total);
  {
    std::vector<std::uint32_t> fill(offsets.begin(), offsets.end() - 1);
    for (std::size_t t = 0; t < spans.size(); ++t) {
      const Span& s = spans[t];
      for (std::uint32_t k = s.k0; k <= s.k1 && s.k0 <= s.k1; ++k) {
        for (std::uint32_t b = s.b0; b <= s.b1; ++b)
          cellTriangles[fill[k * rowBlocks + b]++] = static_cast<std::uint32_t>(t);
      }
    }
  }
  spans = {};
  prepare.report(0.6);
  prepare.throwIfCancelled();

  // The caps in world coordinates, and the bricks they matter in.
  const voxelize_detail::CapField caps =
      test.caps().empty()
          ? voxelize_detail::CapField()
          : voxelize_detail::CapField(test, meshToWorld, grid, prepare.part(0.6, 1.0));
  prepare.report(1.0);

  // Voxel orientation to world orientation: a mirrored grid turns W's sign.
  const int handedness = gridDet > 0.0 ? 1 : -1;
  std::uint8_t* out = reinterpret_cast<std::uint8_t*>(mask.bytes().data());
  TaskSteps steps(sweep, cells);
  struct Scratch {
    std::vector<std::int32_t> delta;
    std::vector<std::uint8_t> touched;
  };
  parallelAccumulate(
      0, cells, 1, 0, [&] { return Scratch{}; },
      [&](Scratch& scratch, std::size_t lo, std::size_t hi) {
        for (std::size_t cell = lo; cell < hi; ++cell) {
          steps.begin();
          const std::size_t k = cell / rowBlocks, block = cell % rowBlocks;
          const std::size_t j0 = block * kRowsPerCell;
          const std::size_t rows = std::min(kRowsPerCell, e.y - j0);
          // Deltas are cleared as they are used, so only once per scratch.
          if (scratch.delta.empty()) {
            scratch.delta.assign(kRowsPerCell * e.x, 0);
            scratch.touched.assign(kRowsPerCell, 0);
          }
          const std::int64_t qz = static_cast<std::int64_t>(k) * kOne;
          for (std::uint32_t n = offsets[cell]; n < offsets[cell + 1]; ++n) {
            const auto& tri = triangles[cellTriangles[n]];
            const Vertex* a = &vertices[tri[0]];
            const Vertex* b = &vertices[tri[1]];
            const Vertex* c = &vertices[tri[2]];
            const Int128 area = edgeFunction(*a, *b, c->y, c->z);
            // Entering along +x through a face whose normal has x < 0 adds 1.
            const std::int32_t entry = area > 0 ? -1 : 1;
            if (area < 0)
              std::swap(b, c);
            const double whole = static_cast<double>(area < 0 ? -area : area);
            const std::int64_t ya = std::max<std::int64_t>(static_cast<std::int64_t>(j0),
                                                           ceilDiv(std::min({a->y, b->y, c->y})));
            const std::int64_t yb = std::min(static_cast<std::int64_t>(j0 + rows) - 1,
                                             floorDiv(std::max({a->y, b->y, c->y})));
            for (std::int64_t j = ya; j <= yb; ++j) {
              const std::int64_t qy = j * kOne;
              if (!leftOf(*a, *b, qy, qz) || !leftOf(*b, *c, qy, qz) || !leftOf(*c, *a, qy, qz))
                continue;
              const double la = static_cast<double>(edgeFunction(*b, *c, qy, qz));
              const double lb = static_cast<double>(edgeFunction(*c, *a, qy, qz));
              const double lc = static_cast<double>(edgeFunction(*a, *b, qy, qz));
              const double x = (la * a->x + lb * b->x + lc * c->x) / whole;
              if (!(x < lastX))
                continue;
              const std::size_t start = x < 0.0 ? 0 : static_cast<std::size_t>(std::floor(x)) + 1;
              const std::size_t row = static_cast<std::size_t>(j) - j0;
              scratch.delta[row * e.x + start] += entry;
              scratch.touched[row] = 1;
            }
          }
          for (std::size_t row = 0; row < rows; ++row) {
            const std::size_t j = j0 + row;
            std::uint8_t* line = out + (k * e.y + j) * e.x;
            std::int32_t* d = scratch.delta.data() + row * e.x;
            if (!scratch.touched[row]) {
              std::memset(line, 0, e.x);
            } else {
              std::int32_t w = 0;
              for (std::size_t i = 0; i < e.x; ++i) {
                w += d[i];
                d[i] = w;  // kept for the caps below
                line[i] = w != 0 ? 1 : 0;
              }
            }
            std::size_t brick = caps.empty() ? 0 : caps.rowBrick(j, k);
            for (std::size_t i0 = 0; !caps.empty() && i0 < e.x; i0 += caps.brickWidth(), ++brick) {
              if (!caps.matters(brick))
                continue;
              for (std::size_t i = i0; i < std::min(e.x, i0 + caps.brickWidth()); ++i) {
                const int W = scratch.touched[row] ? d[i] * handedness : 0;
                line[i] = caps.inside(W, i, j, k, brick) ? 1 : 0;
              }
            }
            if (scratch.touched[row]) {
              std::fill(d, d + e.x, 0);
              scratch.touched[row] = 0;
            }
          }
          steps.finish();
        }
      });
  task.report(1.0);
  return mask;
}

}  // namespace fluxel

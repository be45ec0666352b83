#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "core/Mesh.h"
#include "core/Volume.h"
#include "process/Task.h"

namespace fluxel {

// Masks from meshes: which voxel centres of a grid lie inside a triangle
// mesh (see docs/meshes.md, "Masks from meshes").
//
// The inside test. A point p is inside when the mesh's generalized winding
// number w(p) (the signed solid angle the triangles subtend at p, over 4π)
// satisfies |w(p)| >= 0.5. For a closed surface w is an integer: 1 inside an
// outward-facing surface, -1 inside an inward-facing (inside-out) one, 0
// outside, so the test does not depend on the orientation; a shell nested in
// another with the opposite orientation makes a hollow (w = 0 between them),
// one with the same orientation does not (w = 2). For a surface with holes w
// varies smoothly across each hole, and is close to the closed surface's
// value away from it: a hole does not flip what lies behind it, as a count
// of ray crossings would. Points exactly on the plane of a flat hole see half
// of a surface that continues on one side (w = 0.5) and count as inside.
//
// Before w is taken the mesh is welded (vertices at equal positions become
// one) and made consistently oriented where its edges allow: along every
// edge shared by exactly two triangles the two must run it in opposite
// directions, and the triangles of each such connected surface that
// disagree with the larger part of it (by area) are turned over. So a mesh
// with a few flipped triangles gives the mask of the mesh without them;
// surfaces that cannot be oriented (a Möbius strip) are taken as they are.
//
// How it is computed. What remains open after orienting (the edges that no
// reverse edge cancels) is grouped into loops, and each loop is closed by a
// fan of triangles from its centroid (a cap). The mesh with its caps is
// closed, so its winding number W is an integer, found exactly for every
// voxel column by crossing the column with the triangles in exact
// (fixed-point, 2^-24 voxel) arithmetic, with a tie rule that counts a
// column through a shared edge or vertex exactly once. The mesh's own
// w = W - w_caps, where w_caps is evaluated (exact solid angles in world
// coordinates) only near the caps, where a bound on it could change the
// decision; elsewhere W decides. Closed meshes need no caps: their masks are
// exact at every voxel centre not within about 1e-7 voxel of the surface.

// Voxel (i, j, k) of the grid has its centre at voxelToWorld · (i, j, k, 1)
// (core/WorldFrame.h, voxelToWorld): any affine map, rotated grids
// included.
struct VoxelGrid {
  Extent extent;
  glm::dmat4 voxelToWorld{1.0};
};

// The topology of one mesh, built once and reused for every placement of it
// (only the transform changes when a mesh is moved): the welded, oriented
// triangles and the caps that close its holes.
class MeshInsideTest {
 public:
  // Throws Error(Inconsistent or Corrupt) for a mesh without triangles, with a
  // coordinate that is not finite or an index out of range; Cancelled when
  // the task is cancelled.
  explicit MeshInsideTest(const TriangleMesh& mesh, TaskSpan task = {});

  // Watertight after welding and orienting: no caps were needed, and masks
  // are exact.
  bool closed() const { return caps_.empty(); }
  // Loops of open edges closed by a cap (holes, or the rims of a surface
  // that is not closed).
  std::size_t capCount() const { return caps_.size(); }
  // Triangles turned over to agree with their neighbours.
  std::size_t flippedTriangles() const { return flipped_; }
  // Triangles used (degenerate ones, with two equal corners, are dropped).
  std::size_t triangleCount() const { return meshTriangles_; }

  // The generalized winding number of the (welded, oriented) mesh at a world
  // point, the mesh placed by `meshToWorld`: a sum over all triangles, for
  // single points (a mask uses the column sweep instead).
  double windingNumber(const glm::dmat4& meshToWorld, const glm::dvec3& world) const;

  // What voxelize uses: welded positions in the mesh's coordinates (then one
  // centroid per cap of more than three edges), oriented triangles (the
  // mesh's, then the caps': the loop's triangle turned, or a fan from the
  // centroid), and for each cap its loop (vertex indices, in the mesh's
  // direction).
  struct Cap {
    static constexpr std::uint32_t kNoCentre = 0xffffffffu;
    std::uint32_t centre = kNoCentre;  // index of its centroid vertex
    std::uint32_t firstTriangle = 0, triangleCount = 0;
    std::vector<std::uint32_t> loop;
  };
  const std::vector<glm::dvec3>& positions() const { return positions_; }
  const std::vector<std::array<std::uint32_t, 3>>& triangles() const { return triangles_; }
  const std::vector<Cap>& caps() const { return caps_; }

 private:
  std::vector<glm::dvec3> positions_;
  std::vector<std::array<std::uint32_t, 3>> triangles_;
  std::vector<Cap> caps_;
  std::size_t meshTriangles_ = 0;
  std::size_t flipped_ = 0;
};

// The mask of the mesh on `grid`: an UInt8 volume of grid.extent, 1 where
// the voxel centre is inside (|w| >= 0.5), 0 elsewhere; its spacing is the
// lengths of the grid's axes (the columns of voxelToWorld). `meshToWorld`
// places the mesh (core/Mesh.h, meshToWorld). Parallel over all cores.
// Throws Error(InvalidArgument) for a grid without voxels, a transform that
// is not finite or not invertible, or a mesh that lies beyond 2^36 voxels of
// the grid; Error(TooLarge) naming the size when the volume cannot be
// allocated; Cancelled when the task is cancelled.
Volume voxelize(const MeshInsideTest& test, const glm::dmat4& meshToWorld, const VoxelGrid& grid,
                TaskSpan task = {});

}  // namespace fluxel

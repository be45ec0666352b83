#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include <glm/mat4x4.hpp>

#include "core/Mesh.h"
#include "core/Volume.h"
#include "process/Task.h"

namespace fluxel {

// What to make a surface of: the voxels at or above `threshold` (raw voxel
// units; NaN voxels are below), or, when `label` is set, the voxels equal to
// it (one object of a label volume, or a mask with label 1).
struct IsosurfaceOptions {
  double threshold = 0.0;
  std::optional<double> label;
  // Voxel coordinates (voxel centres at integers) to the mesh's frame:
  // core/WorldFrame.h voxelToWorld for the world frame in µm.
  glm::dmat4 voxelToWorld{1.0};
  unsigned threads = 0;  // 0 = all cores
};

// Marching cubes: the closed surface between the voxels inside and outside,
// with one vertex on every grid edge whose ends differ, shared by the cubes
// around that edge. Outside the volume counts as outside, so an object
// touching the border is closed there, on the faces of the volume's box
// (half a voxel beyond the outer voxel centres). A threshold surface crosses
// an edge where the linear interpolation of its two voxels meets the
// threshold (kept 1/256 of the edge away from either voxel, so that no two
// vertices coincide); a label surface crosses at the edge's middle.
// Each cube is triangulated by isosurfaceCases(): every face with two
// diagonal corners inside keeps those corners apart, a rule that depends on
// the face's corners alone, so the cubes on either side agree and the
// surface is watertight: every edge shared by two triangles, used once in
// each direction, triangles counter-clockwise seen from outside. Normals
// point outward: a threshold surface's from the data's gradient (central
// differences, interpolated along the edge), a label surface's from its
// faces (area-weighted), as the gradient of a 0/1 object is too coarse.
// Parallel over z slabs; the result is the same whatever the thread count.
// Reports progress through `task`, throws Cancelled; throws Error(TooLarge)
// when the surface would need more than 2^32 vertices or more memory than
// there is (counted before anything is allocated).
TriangleMesh isosurface(const Volume& volume, const IsosurfaceOptions& options, TaskSpan task = {});

// The triangulation of one cube, by its case: bit c is set when corner c,
// at offset (c & 1, (c >> 1) & 1, (c >> 2) & 1), is inside. Triangles list
// the cube's edges whose vertices they join; edges 0-3 run along x (from
// corners 0, 2, 4, 6), 4-7 along y (from corners 0, 1, 4, 5), 8-11 along z
// (from corners 0, 1, 2, 3). Derived when first asked for, not typed in:
// see Isosurface.cpp.
struct IsosurfaceCase {
  std::uint8_t triangleCount = 0;
  std::array<std::array<std::uint8_t, 3>, 12> triangles{};
};
const std::array<IsosurfaceCase, 256>& isosurfaceCases();

// Corner (0-7) at each end of cube edge e (0-11).
std::array<int, 2> isosurfaceEdgeCorners(int edge);

}  // namespace fluxel

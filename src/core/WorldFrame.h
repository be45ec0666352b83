#pragma once

#include <string>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "core/Project.h"
#include "core/Volume.h"

namespace fluxel {

// The world frame every dataset of a view (and later every mesh) is placed
// in: physical units (the first dataset's unit, µm for confocal data), axes
// as the voxel axes run (x right, y down, z into the stack in the +z view).
// A dataset's voxel (i, j, k) has its centre at
//   offset + c + R · ((i, j, k) · spacing − c),  c = (extent − 1) / 2 · spacing,
// and covers half a voxel either way (core/Project.h, Placement).

// The matrix from a dataset's voxel coordinates (voxel centres at integers)
// to world coordinates.
glm::dmat4 voxelToWorld(Extent extent, const glm::dvec3& spacing, const Placement& placement);

// The placement of a box of a dataset's voxels (its voxel 0 at `origin` of
// the whole, `whole` voxels) that puts each of its voxels where the whole,
// placed by `placement`, has it: rotation about the whole's centre stays.
Placement boxPlacement(const Placement& placement, Extent whole, Extent origin, Extent box,
                       const glm::dvec3& spacing);

// An axis-aligned box in the world frame.
struct WorldBox {
  glm::dvec3 min{0.0}, max{0.0};
};
// What a dataset covers: its voxels' box, transformed.
WorldBox worldBox(Extent extent, const glm::dvec3& spacing, const Placement& placement);

// A regular grid of the world frame: voxel (i, j, k) at origin + (i, j, k) ·
// spacing. The renderers draw volumes that share one grid; datasets on
// other grids are resampled onto the view's (process/Resample.h).
struct WorldGrid {
  glm::dvec3 origin{0.0};  // centre of voxel 0
  glm::dvec3 spacing{1.0};
  Extent extent{};
  bool operator==(const WorldGrid&) const = default;
};

// One dataset as a view places it.
struct PlacedExtent {
  Extent extent{};
  glm::dvec3 spacing{1.0};  // in the world's unit
  Placement placement;
};

// The grid that holds every dataset: the union of their boxes at the finest
// spacing along each axis, its points on the first dataset's voxel centres
// (so that the first dataset, unrotated, is resampled exactly). When that
// grid would exceed `maxVoxels` its spacing grows by the same factor on
// every axis until it fits.
WorldGrid unionGrid(const std::vector<PlacedExtent>& datasets, std::size_t maxVoxels);

// How many world units one `unit` is, for units of length Fluxel knows
// (nm, µm, mm, cm, m and their spellings), relative to µm; 0 for others
// (pixels, empty), which are taken to be the world's unit as they are.
double micrometresPer(const std::string& unit);

}  // namespace fluxel

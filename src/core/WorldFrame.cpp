#include "core/WorldFrame.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/gtc/matrix_transform.hpp>

#include "core/Error.h"

namespace fluxel {

glm::dmat4 voxelToWorld(Extent extent, const glm::dvec3& spacing, const Placement& placement) {
  const glm::dvec3 n(static_cast<double>(extent.x), static_cast<double>(extent.y),
                     static_cast<double>(extent.z));
  const glm::dvec3 centre = (n - 1.0) * 0.5 * spacing;
  glm::dmat4 rotation(1.0);
  rotation = glm::rotate(rotation, glm::radians(placement.rotation.z), glm::dvec3(0, 0, 1));
  rotation = glm::rotate(rotation, glm::radians(placement.rotation.y), glm::dvec3(0, 1, 0));
  rotation = glm::rotate(rotation, glm::radians(placement.rotation.x), glm::dvec3(1, 0, 0));
  return glm::translate(glm::dmat4(1.0), placement.offset + centre) * rotation *
         glm::translate(glm::dmat4(1.0), -centre) * glm::scale(glm::dmat4(1.0), spacing);
}

Placement boxPlacement(const Placement& placement, Extent whole, Extent origin, Extent box,
                       const glm::dvec3& spacing) {
  auto v = [](Extent e) {
    return glm::dvec3(static_cast<double>(e.x), static_cast<double>(e.y), static_cast<double>(e.z));
  };
  // World of voxel i of the box: offset + C + R((i + o)s - C), C the
  // whole's centre; as a placement of the box (centre c) it is
  // offset' + c + R(i s - c), so offset' = offset + C - c + R(c + o s - C).
  const glm::dvec3 C = (v(whole) - 1.0) * 0.5 * spacing;
  const glm::dvec3 c = (v(box) - 1.0) * 0.5 * spacing;
  const glm::dmat4 rotation = voxelToWorld(Extent{1, 1, 1}, glm::dvec3(1.0),
                                           Placement{glm::dvec3(0.0), placement.rotation});
  const glm::dvec3 turned(rotation * glm::dvec4(c + v(origin) * spacing - C, 0.0));
  Placement p = placement;
  p.offset = placement.offset + C - c + turned;
  return p;
}

WorldBox worldBox(Extent extent, const glm::dvec3& spacing, const Placement& placement) {
  const glm::dmat4 m = voxelToWorld(extent, spacing, placement);
  WorldBox box{glm::dvec3(std::numeric_limits<double>::max()),
               glm::dvec3(std::numeric_limits<double>::lowest())};
  for (int i = 0; i < 8; ++i) {
    const glm::dvec4 corner((i & 1 ? static_cast<double>(extent.x) : 0.0) - 0.5,
                            (i & 2 ? static_cast<double>(extent.y) : 0.0) - 0.5,
                            (i & 4 ? static_cast<double>(extent.z) : 0.0) - 0.5, 1.0);
    const glm::dvec3 p(m * corner);
    box.min = glm::min(box.min, p);
    box.max = glm::max(box.max, p);
  }
  return box;
}

WorldGrid unionGrid(const std::vector<PlacedExtent>& datasets, std::size_t maxVoxels) {
  if (datasets.empty())
    throw Error(ErrorCode::InvalidArgument, "no dataset to place");
  WorldBox box = worldBox(datasets[0].extent, datasets[0].spacing, datasets[0].placement);
  glm::dvec3 spacing = datasets[0].spacing;
  for (const PlacedExtent& d : datasets) {
    if (!(d.spacing.x > 0 && d.spacing.y > 0 && d.spacing.z > 0))
      throw Error(ErrorCode::InvalidArgument, "a dataset's spacing must be positive");
    const WorldBox b = worldBox(d.extent, d.spacing, d.placement);
    box.min = glm::min(box.min, b.min);
    box.max = glm::max(box.max, b.max);
    spacing = glm::min(spacing, d.spacing);
  }
  // Grid points on the first dataset's voxel centres where its spacing is
  // the grid's: the first point at or just inside the box's low corner.
  const glm::dvec3 first(
      voxelToWorld(datasets[0].extent, datasets[0].spacing, datasets[0].placement) *
      glm::dvec4(0.0, 0.0, 0.0, 1.0));
  auto gridAt = [&](const glm::dvec3& s) {
    WorldGrid grid;
    grid.spacing = s;
    const glm::dvec3 lowest = box.min + 0.5 * s;
    grid.origin = first - glm::ceil((first - lowest) / s - 1e-9) * s;
    const glm::dvec3 reach = glm::ceil((box.max - (grid.origin - 0.5 * s)) / s - 1e-9);
    grid.extent = {static_cast<std::size_t>(std::max(1.0, reach.x)),
                   static_cast<std::size_t>(std::max(1.0, reach.y)),
                   static_cast<std::size_t>(std::max(1.0, reach.z))};
    return grid;
  };
  auto voxels = [](const WorldGrid& g) {
    return static_cast<double>(g.extent.x) * static_cast<double>(g.extent.y) *
           static_cast<double>(g.extent.z);
  };
  WorldGrid grid = gridAt(spacing);
  if (maxVoxels > 0 && voxels(grid) > static_cast<double>(maxVoxels)) {
    spacing *= std::cbrt(voxels(grid) / static_cast<double>(maxVoxels));
    for (grid = gridAt(spacing); voxels(grid) > static_cast<double>(maxVoxels);
         grid = gridAt(spacing))
      spacing *= 1.02;  // the cells rounded up at the edges
  }
  return grid;
}

double micrometresPer(const std::string& unit) {
  if (unit == "nm" || unit == "nanometer" || unit == "nanometre")
    return 1e-3;
  if (unit == "µm" || unit == "μm" || unit == "um" || unit == "micron" || unit == "micrometer" ||
      unit == "micrometre" || unit == "microns")
    return 1.0;
  if (unit == "mm" || unit == "millimeter" || unit == "millimetre")
    return 1e3;
  if (unit == "cm")
    return 1e4;
  if (unit == "m" || unit == "meter" || unit == "metre")
    return 1e6;
  return 0.0;
}

}  // namespace fluxel

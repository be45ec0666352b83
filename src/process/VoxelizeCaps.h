#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "process/Voxelize.h"

// The caps of process/Voxelize.h in world coordinates: where their solid
// angle could change a voxel's decision, and the decision there.
namespace fluxel::voxelize_detail {

class CapField {
 public:
  CapField() = default;
  CapField(const MeshInsideTest& test, const glm::dmat4& meshToWorld, const VoxelGrid& grid,
           TaskSpan task);

  bool empty() const { return caps_.empty(); }
  // Voxels per brick along x, and the brick holding voxel (0, j, k); the
  // bricks of a row follow it.
  std::size_t brickWidth() const { return size_[0]; }
  std::size_t rowBrick(std::size_t j, std::size_t k) const {
    return ((k / size_[2]) * count_[1] + j / size_[1]) * count_[0];
  }
  // False where the closed surface's W alone decides every voxel of the brick.
  bool matters(std::size_t brick) const { return nearBegin_[brick] != nearEnd_[brick]; }
  // Inside or not at voxel (i, j, k) of a brick that matters, from the closed
  // surface's winding number W (in world orientation).
  bool inside(int W, std::size_t i, std::size_t j, std::size_t k, std::size_t brick) const;

 private:
  struct Cap {
    glm::dvec3 centre{0.0};              // world
    double radius = 0.0;                 // a ball about the centre holding the cap
    double area = 0.0;                   // of its triangles together
    std::uint32_t first = 0, count = 0;  // its triangles in triangles_
  };
  struct Triangle {
    glm::dvec3 a, b, c;  // world, as the sweep orients them
    glm::dvec3 normal;   // unit (zero for a degenerate one)
    double area;
  };
  double sphereBound(std::size_t c, const glm::dvec3& p, double extra) const;
  double tightBound(std::size_t c, const glm::dvec3& p, double extra) const;
  double winding(std::size_t c, const glm::dvec3& p) const;
  void accumulate(const glm::dvec3& p, const std::uint32_t* list, std::size_t count, double share,
                  double& w, double& margin) const;
  void buildBlock(std::size_t block, std::vector<std::vector<std::uint32_t>>& lists);

  std::vector<Cap> caps_;
  std::vector<Triangle> triangles_;
  // The caps by their centres in a grid of cubes; beyond farReach_ of a
  // point (and the largest cap's radius) all caps together add at most
  // farRest_.
  glm::dvec3 gridOrigin_{0.0};
  double cellSide_ = 1.0, farReach_ = 0.0, farRest_ = 0.0, maxRadius_ = 0.0;
  std::size_t cells_[3] = {1, 1, 1};
  std::vector<std::uint32_t> cellStart_, cellCaps_;
  glm::dmat4 voxelToWorld_{1.0};
  Extent extent_;
  std::size_t size_[3] = {1, 1, 1};    // voxels per brick
  std::size_t count_[3] = {0, 0, 0};   // bricks
  std::size_t blocks_[3] = {0, 0, 0};  // blocks of bricks
  // Per block: the caps that may matter in it, and a bound on the others.
  std::vector<std::uint32_t> candidateBegin_, candidateEnd_, candidates_;
  std::vector<double> blockRest_;
  // Per brick: the caps taken one by one there, a bound on the others.
  std::vector<std::uint32_t> nearBegin_, nearEnd_, near_;
  std::vector<double> brickRest_;
};

}  // namespace fluxel::voxelize_detail

// Masks of meshes with holes (process/Voxelize.h): the inside is kept where
// a count of ray crossings flips it, and near the holes the mask follows
// the winding number summed over every triangle. Also the refusals.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <set>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "core/Error.h"
#include "core/WorldFrame.h"
#include "process/Voxelize.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

constexpr double kPi = std::numbers::pi;

VoxelGrid gridOf(Extent e, glm::dvec3 spacing) {
  return {e, voxelToWorld(e, spacing, {})};
}

glm::dvec3 centreOf(const VoxelGrid& g, std::size_t i, std::size_t j, std::size_t k) {
  return glm::dvec3(g.voxelToWorld * glm::dvec4(static_cast<double>(i), static_cast<double>(j),
                                                static_cast<double>(k), 1.0));
}

std::uint8_t at(const Volume& v, std::size_t i, std::size_t j, std::size_t k) {
  return v.voxels<std::uint8_t>()[v.index(i, j, k)];
}

glm::dvec3 vertex(const TriangleMesh& m, const glm::dmat4& place, std::uint32_t v) {
  return glm::dvec3(place * glm::dvec4(glm::dvec3(m.positions[v]), 1.0));
}

// The generalized winding number by its definition: the solid angles of all
// triangles (Van Oosterom and Strackee), over 4π.
double windingNumber(const TriangleMesh& m, const glm::dmat4& place, const glm::dvec3& p) {
  double sum = 0.0;
  for (const auto& t : m.triangles) {
    const glm::dvec3 a = vertex(m, place, t[0]) - p, b = vertex(m, place, t[1]) - p,
                     c = vertex(m, place, t[2]) - p;
    const double la = glm::length(a), lb = glm::length(b), lc = glm::length(c);
    sum += 2.0 *
           std::atan2(glm::dot(a, glm::cross(b, c)), la * lb * lc + glm::dot(a, b) * lc +
                                                         glm::dot(b, c) * la + glm::dot(c, a) * lb);
  }
  return sum / (4.0 * kPi);
}

// A hole: the triangles taken out, and the reach of their solid angle: a
// patch of area A within r of its centre c changes w by at most
// A / (4π (d - r)²) at distance d from c.
struct Hole {
  glm::dvec3 centre{0.0};
  double radius = 0.0, area = 0.0;
  // Beyond this, the patch changes w by at most `share`.
  double reach(double share) const { return radius + std::sqrt(area / (4.0 * kPi * share)); }
};

TriangleMesh without(const TriangleMesh& m, const std::set<std::size_t>& removed,
                     const glm::dmat4& place, std::vector<Hole>& holes,
                     const std::vector<std::set<std::size_t>>& groups) {
  for (const auto& group : groups) {
    Hole h;
    std::size_t n = 0;
    for (std::size_t t : group) {
      for (std::uint32_t v : m.triangles[t]) {
        h.centre += vertex(m, place, v);
        ++n;
      }
    }
    h.centre /= static_cast<double>(n);
    for (std::size_t t : group) {
      const auto& tri = m.triangles[t];
      const glm::dvec3 a = vertex(m, place, tri[0]), b = vertex(m, place, tri[1]),
                       c = vertex(m, place, tri[2]);
      h.area += 0.5 * glm::length(glm::cross(b - a, c - a));
      for (const glm::dvec3& p : {a, b, c})
        h.radius = std::max(h.radius, glm::length(p - h.centre));
    }
    holes.push_back(h);
  }
  TriangleMesh out = m;
  out.triangles.clear();
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    if (!removed.count(t))
      out.triangles.push_back(m.triangles[t]);
  }
  return out;
}

// Ray parity along +x: inside when an odd number of triangles is crossed
// before the voxel centre (what a stencil made by counting crossings does).
std::vector<std::uint8_t> parityRow(const TriangleMesh& m, const glm::dmat4& place,
                                    const VoxelGrid& g, std::size_t j, std::size_t k) {
  const glm::dvec3 o = centreOf(g, 0, j, k);
  std::vector<double> xs;
  for (const auto& t : m.triangles) {
    const glm::dvec3 a = vertex(m, place, t[0]), b = vertex(m, place, t[1]),
                     c = vertex(m, place, t[2]);
    const double area = (b.y - a.y) * (c.z - a.z) - (b.z - a.z) * (c.y - a.y);
    if (area == 0.0)
      continue;
    auto edge = [&](const glm::dvec3& u, const glm::dvec3& v) {
      return ((v.y - u.y) * (o.z - u.z) - (v.z - u.z) * (o.y - u.y)) / area;
    };
    const double la = edge(b, c), lb = edge(c, a), lc = edge(a, b);
    if (la >= 0 && lb >= 0 && lc >= 0)
      xs.push_back(la * a.x + lb * b.x + lc * c.x);
  }
  std::vector<std::uint8_t> row(g.extent.x);
  for (std::size_t i = 0; i < row.size(); ++i) {
    const double x = centreOf(g, i, j, k).x;
    row[i] = static_cast<std::uint8_t>(
        std::count_if(xs.begin(), xs.end(), [&](double c) { return c < x; }) % 2);
  }
  return row;
}

// The ellipsoid's triangles: 96 top fan ones (even indices below 192), then
// two per quad of ring i (from 1) and segment j.
std::size_t quad(int i, int j, int half) {
  return 192 + ((i - 1) * 96 + j) * 2 + half;
}

TEST(VoxelizeHoles, AHoledEllipsoidKeepsItsInsideWhereParityFlipsIt) {
  const TriangleMesh closed = makeShape(ShapeKind::Ellipsoid, {12.0f, 10.0f, 9.0f});
  const glm::dmat4 place = glm::translate(glm::dmat4(1.0), glm::dvec3(8.05, 6.93, 7.14));
  std::vector<std::set<std::size_t>> groups(3);
  for (std::size_t j = 0; j < 96; ++j)
    groups[0].insert(2 * j);  // the top pole's fan
  for (int i = 22; i < 27; ++i) {
    for (int j = 46; j < 51; ++j) {  // facing -x at the equator
      groups[1].insert(quad(i, j, 0));
      groups[1].insert(quad(i, j, 1));
    }
  }
  groups[2].insert(quad(35, 10, 0));  // one triangle
  std::set<std::size_t> removed;
  for (const auto& g : groups)
    removed.insert(g.begin(), g.end());
  std::vector<Hole> holes;
  const TriangleMesh holed = without(closed, removed, place, holes, groups);

  const MeshInsideTest test(holed);
  EXPECT_FALSE(test.closed());
  EXPECT_EQ(test.capCount(), 3u);
  const VoxelGrid g = gridOf({56, 48, 16}, {0.3, 0.3, 1.1});
  const Volume mask = voxelize(test, place, g);
  const Volume reference = voxelize(MeshInsideTest(closed), place, g);

  // Away from the holes, the closed mesh's mask; parity along rows through
  // the side hole differs from it there.
  std::size_t far = 0, differ = 0, parityWrong = 0, rowsThroughHole = 0;
  for (std::size_t k = 0; k < g.extent.z; ++k) {
    for (std::size_t j = 0; j < g.extent.y; ++j) {
      const glm::dvec3 o = centreOf(g, 0, j, k);
      const bool throughHole = std::abs(o.y - holes[1].centre.y) < 0.5 * holes[1].radius &&
                               std::abs(o.z - holes[1].centre.z) < 0.5 * holes[1].radius;
      std::vector<std::uint8_t> parity;
      if (throughHole) {
        parity = parityRow(holed, place, g, j, k);
        ++rowsThroughHole;
      }
      for (std::size_t i = 0; i < g.extent.x; ++i) {
        const glm::dvec3 p = centreOf(g, i, j, k);
        bool away = true;
        for (const Hole& h : holes)
          away = away && glm::length(p - h.centre) > h.reach(0.15);
        if (!away)
          continue;
        ++far;
        differ += at(mask, i, j, k) != at(reference, i, j, k) ? 1 : 0;
        if (throughHole)
          parityWrong += parity[i] != at(reference, i, j, k) ? 1 : 0;
      }
    }
  }
  EXPECT_GT(far, g.extent.x * g.extent.y * g.extent.z / 2);
  EXPECT_EQ(differ, 0u);
  ASSERT_GT(rowsThroughHole, 0u);
  EXPECT_GT(parityWrong, 30 * rowsThroughHole);  // the row's chord and beyond

  // Near the holes, the winding number of the holed mesh itself decides.
  std::size_t checked = 0, wrong = 0;
  for (std::size_t k = 0; k < g.extent.z; ++k) {
    for (std::size_t j = 0; j < g.extent.y; ++j) {
      for (std::size_t i = 0; i < g.extent.x; ++i) {
        const glm::dvec3 p = centreOf(g, i, j, k);
        bool near = false;
        for (const Hole& h : holes)
          near = near || glm::length(p - h.centre) < h.reach(0.05);
        if (!near || (i + 3 * j + 7 * k) % 3 != 0)
          continue;
        const double w = windingNumber(holed, place, p);
        if (std::abs(std::abs(w) - 0.5) < 1e-6)
          continue;
        ++checked;
        wrong += at(mask, i, j, k) != (std::abs(w) >= 0.5 ? 1 : 0) ? 1 : 0;
      }
    }
  }
  EXPECT_GT(checked, 300u);
  EXPECT_EQ(wrong, 0u);
}

TEST(VoxelizeHoles, AnOpenCanFollowsTheWindingNumberOnAMirroredGridToo) {
  // A cylinder without its top disc: a hole as wide as the shape.
  const TriangleMesh closed = makeShape(ShapeKind::Cylinder, {8.0f, 7.0f, 10.0f});
  TriangleMesh can = closed;
  can.triangles.clear();
  for (const auto& t : closed.triangles) {
    if (!(closed.positions[t[0]].z > 0.0f && closed.positions[t[1]].z > 0.0f &&
          closed.positions[t[2]].z > 0.0f))
      can.triangles.push_back(t);
  }
  ASSERT_EQ(can.triangles.size(), closed.triangles.size() - 96);
  const MeshInsideTest test(can);
  EXPECT_EQ(test.capCount(), 1u);
  const glm::dmat4 place = glm::translate(glm::dmat4(1.0), glm::dvec3(5.1, 4.9, 6.3));
  const VoxelGrid g = gridOf({36, 34, 30}, {0.3, 0.3, 0.45});
  const Volume mask = voxelize(test, place, g);
  std::size_t checked = 0, wrong = 0, inside = 0;
  for (std::size_t k = 0; k < g.extent.z; ++k) {
    for (std::size_t j = 0; j < g.extent.y; j += 2) {
      for (std::size_t i = 0; i < g.extent.x; i += 2) {
        const double w = windingNumber(can, place, centreOf(g, i, j, k));
        if (std::abs(std::abs(w) - 0.5) < 1e-6)
          continue;
        ++checked;
        inside += std::abs(w) >= 0.5 ? 1 : 0;
        wrong += at(mask, i, j, k) != (std::abs(w) >= 0.5 ? 1 : 0) ? 1 : 0;
      }
    }
  }
  EXPECT_GT(inside, 1000u);
  EXPECT_EQ(wrong, 0u) << "of " << checked;

  // The same voxel centres from a grid running the other way along x.
  VoxelGrid mirrored = g;
  mirrored.voxelToWorld =
      g.voxelToWorld * glm::dmat4(glm::dvec4(-1, 0, 0, 0), glm::dvec4(0, 1, 0, 0),
                                  glm::dvec4(0, 0, 1, 0),
                                  glm::dvec4(static_cast<double>(g.extent.x - 1), 0, 0, 1));
  const Volume back = voxelize(test, place, mirrored);
  std::size_t differ = 0;
  for (std::size_t k = 0; k < g.extent.z; ++k) {
    for (std::size_t j = 0; j < g.extent.y; ++j) {
      for (std::size_t i = 0; i < g.extent.x; ++i)
        differ += at(back, g.extent.x - 1 - i, j, k) != at(mask, i, j, k) ? 1 : 0;
    }
  }
  EXPECT_EQ(differ, 0u);
}

// Shells cut open along a rim that is not flat (a quarter, or three, taken
// out of an ellipsoid): the cap that closes such a rim is bent, and near it
// the mesh's winding number, not the closed surface's, decides.
TEST(VoxelizeHoles, AShellOpenAlongABentRimFollowsTheWindingNumber) {
  const TriangleMesh closed = makeShape(ShapeKind::Ellipsoid, {10.0f, 9.0f, 8.0f});
  const glm::dmat4 place = glm::translate(glm::dmat4(1.0), glm::dvec3(6.1, 5.7, 5.3));
  const VoxelGrid g = gridOf({40, 38, 24}, {0.3, 0.3, 0.45});
  for (const bool threeQuarters : {false, true}) {
    TriangleMesh cut = closed;
    cut.triangles.clear();
    for (const auto& t : closed.triangles) {
      const glm::vec3 c = closed.positions[t[0]] + closed.positions[t[1]] + closed.positions[t[2]];
      const bool quarter = c.x > 0.0f && c.z > 0.0f;
      if (quarter == threeQuarters)
        cut.triangles.push_back(t);
    }
    const MeshInsideTest test(cut);
    EXPECT_EQ(test.capCount(), 1u);
    const Volume mask = voxelize(test, place, g);
    std::size_t checked = 0, wrong = 0, inside = 0;
    for (std::size_t k = 0; k < g.extent.z; ++k) {
      for (std::size_t j = 1; j < g.extent.y; j += 4) {
        for (std::size_t i = k % 3; i < g.extent.x; i += 3) {
          const double w = windingNumber(cut, place, centreOf(g, i, j, k));
          if (std::abs(std::abs(w) - 0.5) < 1e-6)
            continue;
          ++checked;
          inside += std::abs(w) >= 0.5 ? 1 : 0;
          wrong += at(mask, i, j, k) != (std::abs(w) >= 0.5 ? 1 : 0) ? 1 : 0;
        }
      }
    }
    EXPECT_GT(inside, 100u);
    EXPECT_EQ(wrong, 0u) << "of " << checked << (threeQuarters ? " (a quarter kept)" : "");
  }
}

// Hundreds of holes (one triangle in twenty taken out, some side by side):
// the caps' bounds add up, and the mask still follows the winding number.
TEST(VoxelizeHoles, ManyHolesFollowTheWindingNumber) {
  const TriangleMesh closed = makeShape(ShapeKind::Ellipsoid, {11.0f, 9.0f, 8.0f});
  TriangleMesh holed = closed;
  holed.triangles.clear();
  std::mt19937 random(11);
  for (const auto& t : closed.triangles) {
    if (random() % 20 != 0)
      holed.triangles.push_back(t);
  }
  const MeshInsideTest test(holed);
  EXPECT_GT(test.capCount(), 300u);
  const glm::dmat4 place = glm::translate(glm::dmat4(1.0), glm::dvec3(6.2, 5.3, 5.1));
  const VoxelGrid g = gridOf({42, 36, 24}, {0.3, 0.3, 0.45});
  const Volume mask = voxelize(test, place, g);
  std::size_t checked = 0, wrong = 0, inside = 0;
  for (std::size_t k = 0; k < g.extent.z; ++k) {
    for (std::size_t j = k % 3; j < g.extent.y; j += 3) {
      for (std::size_t i = j % 4; i < g.extent.x; i += 4) {
        const double w = windingNumber(holed, place, centreOf(g, i, j, k));
        if (std::abs(std::abs(w) - 0.5) < 1e-6)
          continue;
        ++checked;
        inside += std::abs(w) >= 0.5 ? 1 : 0;
        wrong += at(mask, i, j, k) != (std::abs(w) >= 0.5 ? 1 : 0) ? 1 : 0;
      }
    }
  }
  EXPECT_GT(inside, 500u);
  EXPECT_EQ(wrong, 0u) << "of " << checked;
}

TEST(VoxelizeHoles, BadInputIsRefusedClearly) {
  auto code = [](auto&& f) {
    try {
      f();
    } catch (const Error& e) {
      EXPECT_FALSE(std::string(e.what()).empty());
      return e.code();
    }
    return ErrorCode::Cancelled;  // nothing thrown: never expected below
  };
  const TriangleMesh box = makeShape(ShapeKind::Box, {2.0f, 2.0f, 2.0f});
  EXPECT_EQ(code([] { MeshInsideTest t{TriangleMesh{}}; }), ErrorCode::Inconsistent);
  TriangleMesh nan = box;
  nan.positions[3].y = std::nanf("");
  EXPECT_EQ(code([&] { MeshInsideTest t(nan); }), ErrorCode::Corrupt);
  TriangleMesh flat = box;
  for (auto& t : flat.triangles)
    t[1] = t[0];
  EXPECT_EQ(code([&] { MeshInsideTest t(flat); }), ErrorCode::Inconsistent);

  const MeshInsideTest test(box);
  const glm::dmat4 id(1.0);
  EXPECT_EQ(code([&] { voxelize(test, id, {{0, 4, 4}, id}); }), ErrorCode::InvalidArgument);
  const std::size_t big = std::size_t{1} << 20;
  EXPECT_EQ(code([&] { voxelize(test, id, {{big, big, big}, id}); }), ErrorCode::TooLarge);
  EXPECT_EQ(code([&] {
              voxelize(test, id, {{big << 20, big << 20, 1}, id});
            }),
            ErrorCode::TooLarge);
  EXPECT_EQ(code([&] {
              voxelize(test, glm::dmat4(0.0), {{4, 4, 4}, id});
            }),
            ErrorCode::InvalidArgument);
  glm::dmat4 notFinite(1.0);
  notFinite[3][0] = std::nan("");
  EXPECT_EQ(code([&] { voxelize(test, notFinite, {{4, 4, 4}, id}); }), ErrorCode::InvalidArgument);
  EXPECT_EQ(code([&] {
              voxelize(test, glm::translate(id, glm::dvec3(1e12, 0, 0)), {{4, 4, 4}, id});
            }),
            ErrorCode::InvalidArgument);
}

TEST(VoxelizeHoles, ReportsProgressAndCancels) {
  const TriangleMesh shape = makeShape(ShapeKind::Ellipsoid, {6.0f, 6.0f, 6.0f});
  double last = 0.0;
  Task task([&](double f) { last = f; });
  const MeshInsideTest test(shape, TaskSpan(task).part(0.0, 0.2));
  voxelize(test, glm::translate(glm::dmat4(1.0), glm::dvec3(4.0)),
           gridOf({32, 32, 32}, {0.25, 0.25, 0.25}), TaskSpan(task).part(0.2, 1.0));
  EXPECT_EQ(last, 1.0);

  Task cancelled;
  cancelled.cancel();
  EXPECT_THROW(MeshInsideTest(shape, cancelled), Cancelled);
  EXPECT_THROW(voxelize(test, glm::dmat4(1.0), gridOf({32, 32, 32}, {0.25, 0.25, 0.25}), cancelled),
               Cancelled);
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

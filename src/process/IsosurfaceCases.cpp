// The marching-cubes triangulation of the 256 cube cases, derived from the
// cube's geometry when first asked for.
//
// For one case, the surface inside the cube is a set of polygons whose
// sides lie on the cube's faces. On each face, walked counter-clockwise as
// seen from outside the cube, every edge that enters the inside (outside
// corner, then inside corner) is joined to the next edge that leaves it.
// This cuts each inside corner of a face off alone when two diagonal corners
// are inside (the face's ambiguous case), a rule that depends only on that
// face's four corners. The cube across the face walks it the other way and
// joins the same pairs in the opposite direction, so neighbouring cubes
// share every side and the surface is watertight. Every crossed edge enters
// on one of its two faces and leaves on the other, so the sides form closed
// loops, oriented with the inside on their right seen from outside the
// cube: counter-clockwise seen from the outside of the object.
//
// Each loop is triangulated by the triangulation of least diagonal length
// (on the edges' midpoints) that never joins two edges of one cube face
// unless they are neighbours in the loop: such a diagonal is the only kind
// that a neighbouring cube could also make, so with it excluded every edge
// of the mesh is shared by exactly two triangles.

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "process/Isosurface.h"

namespace fluxel {

namespace {

constexpr std::array<std::array<int, 2>, 12> kEdgeCorners{{{0, 1},
                                                           {2, 3},
                                                           {4, 5},
                                                           {6, 7},
                                                           {0, 2},
                                                           {1, 3},
                                                           {4, 6},
                                                           {5, 7},
                                                           {0, 4},
                                                           {1, 5},
                                                           {2, 6},
                                                           {3, 7}}};

// The six faces, corners counter-clockwise seen from outside the cube.
constexpr std::array<std::array<int, 4>, 6> kFaces{
    {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}}};

glm::dvec3 cornerPosition(int c) {
  return {c & 1, (c >> 1) & 1, (c >> 2) & 1};
}

int edgeBetween(int a, int b) {
  for (int e = 0; e < 12; ++e) {
    const auto& ends = kEdgeCorners[static_cast<std::size_t>(e)];
    if ((ends[0] == a && ends[1] == b) || (ends[0] == b && ends[1] == a))
      return e;
  }
  throw std::logic_error("isosurface: corners not joined by an edge");
}

// Bit f set when edge e lies on face f.
std::array<int, 12> edgeFaces() {
  std::array<int, 12> faces{};
  for (std::size_t f = 0; f < kFaces.size(); ++f) {
    for (int k = 0; k < 4; ++k) {
      const int e = edgeBetween(kFaces[f][static_cast<std::size_t>(k)],
                                kFaces[f][static_cast<std::size_t>((k + 1) % 4)]);
      faces[static_cast<std::size_t>(e)] |= 1 << f;
    }
  }
  return faces;
}

// The loops of case `inside`: for each crossed edge, the edge after it.
std::vector<std::vector<int>> caseLoops(int inside) {
  auto in = [&](int corner) { return ((inside >> corner) & 1) != 0; };
  std::array<int, 12> next;
  next.fill(-1);
  for (const auto& face : kFaces) {
    for (int k = 0; k < 4; ++k) {
      const int a = face[static_cast<std::size_t>(k)];
      const int b = face[static_cast<std::size_t>((k + 1) % 4)];
      if (in(a) || !in(b))
        continue;  // not entering
      for (int m = 1; m < 4; ++m) {
        const int c = face[static_cast<std::size_t>((k + m) % 4)];
        const int d = face[static_cast<std::size_t>((k + m + 1) % 4)];
        if (in(c) && !in(d)) {
          int& slot = next[static_cast<std::size_t>(edgeBetween(a, b))];
          if (slot != -1)
            throw std::logic_error("isosurface: an edge enters the inside twice");
          slot = edgeBetween(c, d);
          break;
        }
      }
    }
  }
  std::vector<std::vector<int>> loops;
  std::array<bool, 12> seen{};
  for (int e = 0; e < 12; ++e) {
    if (next[static_cast<std::size_t>(e)] < 0 || seen[static_cast<std::size_t>(e)])
      continue;
    std::vector<int> loop;
    for (int at = e; !seen[static_cast<std::size_t>(at)]; at = next[static_cast<std::size_t>(at)]) {
      seen[static_cast<std::size_t>(at)] = true;
      loop.push_back(at);
      if (next[static_cast<std::size_t>(at)] < 0)
        throw std::logic_error("isosurface: an open loop");
    }
    if (loop.size() < 3 || next[static_cast<std::size_t>(loop.back())] != e)
      throw std::logic_error("isosurface: a loop that does not close");
    loops.push_back(std::move(loop));
  }
  return loops;
}

// Least-length triangulation of one loop without diagonals within a face.
void triangulateLoop(const std::vector<int>& loop, const std::array<int, 12>& faces,
                     IsosurfaceCase& out) {
  const std::size_t n = loop.size();
  constexpr double kNone = std::numeric_limits<double>::infinity();
  auto midpoint = [](int e) {
    const auto& ends = kEdgeCorners[static_cast<std::size_t>(e)];
    return 0.5 * (cornerPosition(ends[0]) + cornerPosition(ends[1]));
  };
  // The cost of joining loop vertices a < b: a side costs nothing.
  auto join = [&](std::size_t a, std::size_t b) {
    if (b == a + 1 || (a == 0 && b == n - 1))
      return 0.0;
    const int ea = loop[a], eb = loop[b];
    if ((faces[static_cast<std::size_t>(ea)] & faces[static_cast<std::size_t>(eb)]) != 0)
      return kNone;
    return glm::length(midpoint(ea) - midpoint(eb));
  };
  std::vector<double> cost(n * n, 0.0);
  std::vector<std::size_t> split(n * n, 0);
  for (std::size_t span = 2; span < n; ++span) {
    for (std::size_t i = 0; i + span < n; ++i) {
      const std::size_t j = i + span;
      double best = kNone;
      for (std::size_t k = i + 1; k < j; ++k) {
        const double c = cost[i * n + k] + cost[k * n + j] + join(i, k) + join(k, j);
        if (c < best) {
          best = c;
          split[i * n + j] = k;
        }
      }
      cost[i * n + j] = best;
    }
  }
  if (!std::isfinite(cost[n - 1]))
    throw std::logic_error("isosurface: a loop with no triangulation");
  // Triangles (i, k, j) with i < k < j keep the loop's orientation.
  std::vector<std::array<std::size_t, 2>> stack{{0, n - 1}};
  while (!stack.empty()) {
    const auto [i, j] = stack.back();
    stack.pop_back();
    if (j < i + 2)
      continue;
    const std::size_t k = split[i * n + j];
    if (out.triangleCount >= out.triangles.size())
      throw std::logic_error("isosurface: too many triangles in one cube");
    out.triangles[out.triangleCount++] = {static_cast<std::uint8_t>(loop[i]),
                                          static_cast<std::uint8_t>(loop[k]),
                                          static_cast<std::uint8_t>(loop[j])};
    stack.push_back({i, k});
    stack.push_back({k, j});
  }
}

std::array<IsosurfaceCase, 256> deriveCases() {
  const std::array<int, 12> faces = edgeFaces();
  std::array<IsosurfaceCase, 256> cases{};
  for (int inside = 0; inside < 256; ++inside) {
    for (const std::vector<int>& loop : caseLoops(inside))
      triangulateLoop(loop, faces, cases[static_cast<std::size_t>(inside)]);
  }
  return cases;
}

}  // namespace

const std::array<IsosurfaceCase, 256>& isosurfaceCases() {
  static const std::array<IsosurfaceCase, 256> cases = deriveCases();
  return cases;
}

std::array<int, 2> isosurfaceEdgeCorners(int edge) {
  return kEdgeCorners.at(static_cast<std::size_t>(edge));
}

}  // namespace fluxel

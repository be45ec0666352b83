// The topology half of process/Voxelize.h: welding, orienting, and the caps
// that close what stays open.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <numbers>

#include <glm/geometric.hpp>

#include "core/Error.h"
#include "process/Voxelize.h"
#include "process/VoxelizeMath.h"

namespace fluxel {

namespace {

using Triangle = std::array<std::uint32_t, 3>;

// Vertex indices with equal positions mapped to one index of the welded list
// (an open-addressing hash of the coordinates' bits; -0 and +0 are equal, as
// they compare). Fills `welded` with the distinct positions.
std::vector<std::uint32_t> weld(const std::vector<glm::vec3>& positions,
                                std::vector<glm::dvec3>& welded) {
  auto bitsOf = [](float f) {
    if (f == 0.0f)
      f = 0.0f;  // -0 to +0
    return std::bit_cast<std::uint32_t>(f);
  };
  const std::size_t n = positions.size();
  std::size_t slots = 16;
  while (slots < 2 * n)
    slots *= 2;
  constexpr std::uint32_t kEmpty = 0xffffffffu;
  std::vector<std::uint32_t> table(slots, kEmpty);  // welded index
  std::vector<std::uint32_t> map(n);
  welded.clear();
  welded.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const glm::vec3& p = positions[i];
    std::uint64_t h = bitsOf(p.x) * 0x9E3779B97F4A7C15ull;
    h ^= (h >> 29) + bitsOf(p.y) * 0xC2B2AE3D27D4EB4Full;
    h ^= (h >> 31) + bitsOf(p.z) * 0x165667B19E3779F9ull;
    h ^= h >> 32;
    std::size_t s = h & (slots - 1);
    for (;;) {
      const std::uint32_t w = table[s];
      if (w == kEmpty) {
        table[s] = static_cast<std::uint32_t>(welded.size());
        map[i] = table[s];
        welded.emplace_back(p);
        break;
      }
      const glm::dvec3& q = welded[w];
      if (q.x == static_cast<double>(p.x) && q.y == static_cast<double>(p.y) &&
          q.z == static_cast<double>(p.z)) {
        map[i] = w;
        break;
      }
      s = (s + 1) & (slots - 1);
    }
  }
  return map;
}

// Union-find over triangles with the parity of each triangle relative to its
// root: parity 1 means "turned over relative to the root".
class ParityForest {
 public:
  explicit ParityForest(std::size_t n) : parent_(n), parity_(n, 0), conflict_(n, 0) {
    for (std::size_t i = 0; i < n; ++i)
      parent_[i] = static_cast<std::uint32_t>(i);
  }
  // (root, parity of t relative to it)
  std::pair<std::uint32_t, std::uint8_t> find(std::uint32_t t) {
    std::uint8_t parity = 0;
    std::uint32_t r = t;
    while (parent_[r] != r) {
      parity ^= parity_[r];
      r = parent_[r];
    }
    // Path compression: point every node of the path at the root directly.
    std::uint8_t p = parity;
    while (parent_[t] != r) {
      const std::uint32_t next = parent_[t];
      const std::uint8_t own = parity_[t];
      parent_[t] = r;
      parity_[t] = p;
      p ^= own;
      t = next;
    }
    return {r, parity};
  }
  // Records that a and b differ by `relation` (0: same orientation).
  void unite(std::uint32_t a, std::uint32_t b, std::uint8_t relation) {
    const auto [ra, pa] = find(a);
    const auto [rb, pb] = find(b);
    if (ra == rb) {
      if ((pa ^ pb) != relation)
        conflict_[ra] = 1;
      return;
    }
    // The smaller index becomes the root (no ranks: path compression keeps the
    // trees flat enough for meshes, whose edges join near neighbours).
    const std::uint32_t root = std::min(ra, rb), child = std::max(ra, rb);
    parent_[child] = root;
    parity_[child] = static_cast<std::uint8_t>(pa ^ pb ^ relation);
    conflict_[root] = static_cast<std::uint8_t>(conflict_[root] | conflict_[child]);
  }
  bool conflicted(std::uint32_t root) const { return conflict_[root] != 0; }

 private:
  std::vector<std::uint32_t> parent_;
  std::vector<std::uint8_t> parity_;
  std::vector<std::uint8_t> conflict_;
};

// Directed edges grouped by their smaller vertex (compressed rows): entry
// (other vertex, triangle · 4 + edge slot). An edge slot e of triangle t runs
// from t[e] to t[(e + 1) % 3].
struct EdgeTable {
  std::vector<std::uint32_t> offsets;  // per vertex, then the end
  std::vector<std::uint32_t> other;
  std::vector<std::uint32_t> use;
};

EdgeTable buildEdges(const std::vector<Triangle>& tris, std::size_t vertices) {
  EdgeTable t;
  t.offsets.assign(vertices + 1, 0);
  for (const Triangle& tri : tris) {
    for (int e = 0; e < 3; ++e)
      ++t.offsets[std::min(tri[e], tri[(e + 1) % 3]) + 1];
  }
  for (std::size_t v = 0; v < vertices; ++v)
    t.offsets[v + 1] += t.offsets[v];
  t.other.resize(t.offsets.back());
  t.use.resize(t.offsets.back());
  std::vector<std::uint32_t> fill(t.offsets.begin(), t.offsets.end() - 1);
  for (std::size_t i = 0; i < tris.size(); ++i) {
    for (std::uint32_t e = 0; e < 3; ++e) {
      const std::uint32_t a = tris[i][e], b = tris[i][(e + 1) % 3];
      const std::uint32_t slot = fill[std::min(a, b)]++;
      t.other[slot] = std::max(a, b);
      t.use[slot] = static_cast<std::uint32_t>(i) * 4 + e;
    }
  }
  // Each row sorted by the other vertex, so that the uses of one edge are
  // adjacent (rows are short: a vertex has a handful of edges).
  for (std::size_t v = 0; v < vertices; ++v) {
    const std::uint32_t lo = t.offsets[v], hi = t.offsets[v + 1];
    for (std::uint32_t i = lo + 1; i < hi; ++i) {
      const std::uint32_t o = t.other[i], u = t.use[i];
      std::uint32_t j = i;
      for (; j > lo && t.other[j - 1] > o; --j) {
        t.other[j] = t.other[j - 1];
        t.use[j] = t.use[j - 1];
      }
      t.other[j] = o;
      t.use[j] = u;
    }
  }
  return t;
}

// True when edge slot `use` runs from the smaller vertex to the larger.
bool forward(const std::vector<Triangle>& tris, std::uint32_t use) {
  const Triangle& t = tris[use / 4];
  const std::uint32_t e = use % 4;
  return t[e] < t[(e + 1) % 3];
}

}  // namespace

MeshInsideTest::MeshInsideTest(const TriangleMesh& mesh, TaskSpan task) {
  checkMesh(mesh, "mesh");
  if (mesh.positions.size() >= 0x7fffffffu || mesh.triangles.size() >= 0x3fffffffu)
    throw Error(ErrorCode::TooLarge, "mesh: too many vertices or triangles for a mask");
  const std::vector<std::uint32_t> map = weld(mesh.positions, positions_);
  task.report(0.15);
  task.throwIfCancelled();

  triangles_.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    const Triangle w = {map[t[0]], map[t[1]], map[t[2]]};
    if (w[0] != w[1] && w[1] != w[2] && w[0] != w[2])
      triangles_.push_back(w);
  }
  meshTriangles_ = triangles_.size();
  if (triangles_.empty())
    throw Error(ErrorCode::Inconsistent, "mesh: every triangle is degenerate (two equal corners)");

  const std::size_t nv = positions_.size();
  const EdgeTable edges = buildEdges(triangles_, nv);
  task.report(0.4);
  task.throwIfCancelled();

  // Orientation: an edge used exactly twice ties its two triangles, equal
  // when they run it in opposite directions. Only when some such edge is run
  // the same way twice can a triangle need turning.
  const std::size_t nt = triangles_.size();
  std::vector<std::uint8_t> turned(nt, 0);
  bool consistent = true;
  for (std::size_t v = 0; v < nv && consistent; ++v) {
    const std::uint32_t lo = edges.offsets[v], hi = edges.offsets[v + 1];
    for (std::uint32_t i = lo; i + 1 < hi; ++i) {
      if (edges.other[i] == edges.other[i + 1] &&
          (i + 2 >= hi || edges.other[i + 2] != edges.other[i]) &&
          (i == lo || edges.other[i - 1] != edges.other[i]) &&
          forward(triangles_, edges.use[i]) == forward(triangles_, edges.use[i + 1])) {
        consistent = false;
        break;
      }
    }
  }
  if (!consistent) {
    ParityForest forest(nt);
    for (std::size_t v = 0; v < nv; ++v) {
      const std::uint32_t lo = edges.offsets[v], hi = edges.offsets[v + 1];
      for (std::uint32_t i = lo; i < hi;) {
        std::uint32_t j = i + 1;
        while (j < hi && edges.other[j] == edges.other[i])
          ++j;
        if (j - i == 2) {
          const std::uint32_t a = edges.use[i], b = edges.use[i + 1];
          const bool same = forward(triangles_, a) != forward(triangles_, b);
          forest.unite(a / 4, b / 4, same ? 0 : 1);
        }
        i = j;
      }
    }
    task.report(0.6);
    task.throwIfCancelled();

    // Per surface, the area of each parity; the larger keeps its orientation.
    std::vector<std::uint8_t> parity(nt);
    std::vector<double> area(2 * nt, 0.0);  // by root: parity 0, parity 1
    for (std::size_t t = 0; t < nt; ++t) {
      const auto [root, p] = forest.find(static_cast<std::uint32_t>(t));
      parity[t] = p;
      const Triangle& tri = triangles_[t];
      const glm::dvec3 n = glm::cross(positions_[tri[1]] - positions_[tri[0]],
                                      positions_[tri[2]] - positions_[tri[0]]);
      area[2 * root + p] += glm::length(n);
    }
    for (std::size_t t = 0; t < nt; ++t) {
      const std::uint32_t root = forest.find(static_cast<std::uint32_t>(t)).first;
      if (forest.conflicted(root))
        continue;
      const std::uint8_t minority = area[2 * root + 1] > area[2 * root] ? 0 : 1;
      if (parity[t] == minority) {
        turned[t] = 1;
        ++flipped_;
      }
    }
  }
  task.report(0.75);
  task.throwIfCancelled();

  // The open boundary: per undirected edge, forward uses minus backward ones
  // (turned triangles counted reversed); a surplus is a boundary edge in its
  // direction, as often as it is left over.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> open;
  for (std::size_t v = 0; v < nv; ++v) {
    const std::uint32_t lo = edges.offsets[v], hi = edges.offsets[v + 1];
    for (std::uint32_t i = lo; i < hi;) {
      std::uint32_t j = i;
      int net = 0;
      for (; j < hi && edges.other[j] == edges.other[i]; ++j) {
        const std::uint32_t u = edges.use[j];
        net += forward(triangles_, u) != (turned[u / 4] != 0) ? 1 : -1;
      }
      const auto a = static_cast<std::uint32_t>(v), b = edges.other[i];
      for (int k = 0; k < net; ++k)
        open.emplace_back(a, b);
      for (int k = 0; k < -net; ++k)
        open.emplace_back(b, a);
      i = j;
    }
  }
  for (std::size_t t = 0; t < nt; ++t) {
    if (turned[t])
      std::swap(triangles_[t][1], triangles_[t][2]);
  }
  task.report(0.85);
  task.throwIfCancelled();

  // Loops: every vertex of the open edges has as many in as out (they bound
  // a chain), so a walk along unused edges only stops where it started. A
  // walk that comes back to a vertex it has passed closes a loop there.
  if (!open.empty()) {
    std::sort(open.begin(), open.end());
    std::vector<std::uint8_t> used(open.size(), 0);
    std::vector<std::uint32_t> next(nv, 0xffffffffu);  // first unused edge out of a vertex
    for (std::size_t e = open.size(); e-- > 0;)
      next[open[e].first] = static_cast<std::uint32_t>(e);
    auto takeEdge = [&](std::uint32_t v) -> std::uint32_t {
      std::uint32_t e = next[v];
      while (e != 0xffffffffu && e < open.size() && open[e].first == v && used[e])
        ++e;
      if (e == 0xffffffffu || e >= open.size() || open[e].first != v) {
        next[v] = 0xffffffffu;
        return 0xffffffffu;
      }
      used[e] = 1;
      next[v] = e + 1;
      return open[e].second;
    };
    std::vector<std::int32_t> onPath(nv, -1);
    std::vector<std::uint32_t> path;
    auto addCap = [&](std::vector<std::uint32_t> loop) {
      Cap cap;
      cap.firstTriangle = static_cast<std::uint32_t>(triangles_.size());
      if (loop.size() == 3) {
        // A triangle's hole is closed by the triangle, turned.
        cap.centre = Cap::kNoCentre;
        cap.triangleCount = 1;
        triangles_.push_back({loop[2], loop[1], loop[0]});
      } else {
        glm::dvec3 c(0.0);
        for (std::uint32_t v : loop)
          c += positions_[v];
        cap.centre = static_cast<std::uint32_t>(positions_.size());
        positions_.push_back(c / static_cast<double>(loop.size()));
        cap.triangleCount = static_cast<std::uint32_t>(loop.size());
        // Boundary edge a -> b is closed by the cap's b -> a: (centre, b, a).
        for (std::size_t i = 0; i < loop.size(); ++i)
          triangles_.push_back({cap.centre, loop[(i + 1) % loop.size()], loop[i]});
      }
      cap.loop = std::move(loop);
      caps_.push_back(std::move(cap));
    };
    for (const auto& start : open) {
      if (next[start.first] == 0xffffffffu)
        continue;
      path.assign(1, start.first);
      onPath[start.first] = 0;
      for (;;) {
        const std::uint32_t v = path.back();
        const std::uint32_t u = takeEdge(v);
        if (u == 0xffffffffu)
          break;  // only at the start, with the path closed
        if (onPath[u] < 0) {
          onPath[u] = static_cast<std::int32_t>(path.size());
          path.push_back(u);
          continue;
        }
        const auto from = static_cast<std::size_t>(onPath[u]);
        std::vector<std::uint32_t> loop(path.begin() + static_cast<std::ptrdiff_t>(from),
                                        path.end());
        for (std::size_t i = from + 1; i < path.size(); ++i)
          onPath[path[i]] = -1;
        path.resize(from + 1);
        addCap(std::move(loop));
      }
      for (std::uint32_t v : path)
        onPath[v] = -1;
    }
  }
  task.report(1.0);
}

double MeshInsideTest::windingNumber(const glm::dmat4& meshToWorld, const glm::dvec3& world) const {
  double sum = 0.0;
  for (std::size_t t = 0; t < meshTriangles_; ++t) {
    const Triangle& tri = triangles_[t];
    const glm::dvec3 a = glm::dvec3(meshToWorld * glm::dvec4(positions_[tri[0]], 1.0)) - world;
    const glm::dvec3 b = glm::dvec3(meshToWorld * glm::dvec4(positions_[tri[1]], 1.0)) - world;
    const glm::dvec3 c = glm::dvec3(meshToWorld * glm::dvec4(positions_[tri[2]], 1.0)) - world;
    sum += voxelize_detail::solidAngle(a, b, c);
  }
  return sum / (4.0 * std::numbers::pi);
}

}  // namespace fluxel

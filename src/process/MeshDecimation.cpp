#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <queue>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

#include "core/Error.h"
#include "process/MeshProcessing.h"

namespace fluxel {

namespace {

// The sum of squared distances to a set of planes: x^T A x + 2 b.x + c.
struct Quadric {
  double a00 = 0, a01 = 0, a02 = 0, a11 = 0, a12 = 0, a22 = 0;
  double b0 = 0, b1 = 0, b2 = 0, c = 0;

  static Quadric plane(const glm::dvec3& n, double d, double weight) {
    Quadric q;
    q.a00 = weight * n.x * n.x;
    q.a01 = weight * n.x * n.y;
    q.a02 = weight * n.x * n.z;
    q.a11 = weight * n.y * n.y;
    q.a12 = weight * n.y * n.z;
    q.a22 = weight * n.z * n.z;
    q.b0 = weight * n.x * d;
    q.b1 = weight * n.y * d;
    q.b2 = weight * n.z * d;
    q.c = weight * d * d;
    return q;
  }
  Quadric& operator+=(const Quadric& o) {
    a00 += o.a00, a01 += o.a01, a02 += o.a02, a11 += o.a11, a12 += o.a12, a22 += o.a22;
    b0 += o.b0, b1 += o.b1, b2 += o.b2, c += o.c;
    return *this;
  }
  double operator()(const glm::dvec3& x) const {
    return a00 * x.x * x.x + a11 * x.y * x.y + a22 * x.z * x.z +
           2.0 * (a01 * x.x * x.y + a02 * x.x * x.z + a12 * x.y * x.z) +
           2.0 * (b0 * x.x + b1 * x.y + b2 * x.z) + c;
  }
};

struct Candidate {
  double cost;
  std::uint32_t u, v;
  std::uint32_t versionU, versionV;
  glm::dvec3 target;
  bool operator>(const Candidate& o) const { return cost > o.cost; }
};

// The point of least error on the merged quadric: the solution of A x = -b
// when it is well conditioned and near the edge, otherwise the best point
// of the edge itself.
glm::dvec3 bestPoint(const Quadric& q, const glm::dvec3& pu, const glm::dvec3& pv) {
  const glm::dmat3 a(q.a00, q.a01, q.a02, q.a01, q.a11, q.a12, q.a02, q.a12, q.a22);
  const double det = glm::determinant(a);
  const double scale = (q.a00 + q.a11 + q.a22) / 3.0;
  const double length = glm::length(pv - pu);
  if (std::abs(det) > 1e-6 * scale * scale * scale) {
    const glm::dvec3 x = glm::inverse(a) * -glm::dvec3(q.b0, q.b1, q.b2);
    if (glm::length(x - 0.5 * (pu + pv)) <= length)
      return x;
  }
  // Along the edge: q(pu + t d) is a quadratic in t.
  const glm::dvec3 d = pv - pu;
  const double e0 = q(pu), e1 = q(pu + 0.5 * d), e2 = q(pv);
  const double curvature = 2.0 * (e0 - 2.0 * e1 + e2);  // second derivative in t
  double t = 0.5;
  if (curvature > 0.0)
    t = std::clamp(0.5 - (e2 - e0) / (2.0 * curvature), 0.0, 1.0);
  else
    t = e0 <= e2 ? 0.0 : 1.0;
  return pu + t * d;
}

class Decimator {
 public:
  explicit Decimator(const TriangleMesh& mesh)
      : positions_(mesh.positions.begin(), mesh.positions.end()),
        triangles_(mesh.triangles),
        alive_(mesh.triangles.size(), 1),
        vertexTriangles_(mesh.positions.size()),
        quadrics_(mesh.positions.size()),
        version_(mesh.positions.size(), 0),
        locked_(mesh.positions.size(), 0),
        aliveCount_(mesh.triangles.size()) {
    for (std::uint32_t t = 0; t < triangles_.size(); ++t) {
      const auto& tri = triangles_[t];
      for (std::uint32_t v : tri)
        vertexTriangles_[v].push_back(t);
      const glm::dvec3 &a = positions_[tri[0]], &b = positions_[tri[1]], &c = positions_[tri[2]];
      glm::dvec3 n = glm::cross(b - a, c - a);
      const double twiceArea = glm::length(n);
      if (!(twiceArea > 0.0))
        continue;
      n /= twiceArea;
      const Quadric q = Quadric::plane(n, -glm::dot(n, a), 0.5 * twiceArea);
      for (std::uint32_t v : tri)
        quadrics_[v] += q;
    }
    // Edges as (low, high, direction); a manifold edge appears twice, once
    // each way. The vertices of any other edge are kept.
    std::vector<std::uint64_t> edges;
    edges.reserve(triangles_.size() * 3);
    for (const auto& tri : triangles_) {
      for (std::size_t e = 0; e < 3; ++e) {
        const std::uint64_t a = tri[e], b = tri[(e + 1) % 3];
        edges.push_back((std::min(a, b) << 33) | (std::max(a, b) << 1) | (a < b ? 0u : 1u));
      }
    }
    std::sort(edges.begin(), edges.end());
    for (std::size_t i = 0; i < edges.size();) {
      std::size_t j = i;
      while (j < edges.size() && (edges[j] >> 1) == (edges[i] >> 1))
        ++j;
      const std::uint32_t a = static_cast<std::uint32_t>(edges[i] >> 33);
      const std::uint32_t b = static_cast<std::uint32_t>((edges[i] >> 1) & 0xFFFFFFFFu);
      const bool manifold = j - i == 2 && (edges[i] & 1u) == 0 && (edges[i + 1] & 1u) == 1;
      if (!manifold || a == b) {
        locked_[a] = 1;
        locked_[b] = 1;
      }
      i = j;
    }
    for (std::size_t i = 0; i < edges.size(); ++i) {
      if ((edges[i] & 1u) != 0)
        continue;
      const std::uint32_t a = static_cast<std::uint32_t>(edges[i] >> 33);
      const std::uint32_t b = static_cast<std::uint32_t>((edges[i] >> 1) & 0xFFFFFFFFu);
      if (!locked_[a] && !locked_[b] && (i == 0 || (edges[i - 1] >> 1) != (edges[i] >> 1)))
        push(a, b);
    }
  }

  void run(std::size_t target, const TaskSpan& task) {
    const std::size_t start = aliveCount_;
    std::size_t done = 0;
    while (aliveCount_ > target && !heap_.empty()) {
      const Candidate c = heap_.top();
      heap_.pop();
      if (version_[c.u] != c.versionU || version_[c.v] != c.versionV)
        continue;
      if (!collapse(c.u, c.v, c.target))
        continue;
      if (++done % 1024 == 0) {
        task.throwIfCancelled();
        task.report(static_cast<double>(start - aliveCount_) / static_cast<double>(start - target) *
                    0.95);
      }
    }
  }

  TriangleMesh result() const {
    TriangleMesh out;
    std::vector<std::uint32_t> index(positions_.size(), ~0u);
    for (std::size_t t = 0; t < triangles_.size(); ++t) {
      if (!alive_[t])
        continue;
      std::array<std::uint32_t, 3> tri;
      for (std::size_t k = 0; k < 3; ++k) {
        std::uint32_t& at = index[triangles_[t][k]];
        if (at == ~0u) {
          at = static_cast<std::uint32_t>(out.positions.size());
          out.positions.emplace_back(positions_[triangles_[t][k]]);
        }
        tri[k] = at;
      }
      out.triangles.push_back(tri);
    }
    computeNormals(out);
    return out;
  }

 private:
  void push(std::uint32_t u, std::uint32_t v) {
    Quadric q = quadrics_[u];
    q += quadrics_[v];
    const glm::dvec3 x = bestPoint(q, positions_[u], positions_[v]);
    heap_.push({std::max(0.0, q(x)), u, v, version_[u], version_[v], x});
  }

  // The distinct other corners of v's living triangles, sorted.
  void neighbours(std::uint32_t v, std::vector<std::uint32_t>& out) const {
    out.clear();
    for (std::uint32_t t : vertexTriangles_[v]) {
      if (!alive_[t])
        continue;
      for (std::uint32_t w : triangles_[t])
        if (w != v)
          out.push_back(w);
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
  }

  bool contains(std::uint32_t t, std::uint32_t v) const {
    const auto& tri = triangles_[t];
    return tri[0] == v || tri[1] == v || tri[2] == v;
  }

  // Merges v into u at `target` when that keeps the surface manifold.
  bool collapse(std::uint32_t u, std::uint32_t v, const glm::dvec3& target) {
    // The two triangles on the edge, and their third corners.
    std::uint32_t shared[2], opposite[2];
    int sharedCount = 0;
    for (std::uint32_t t : vertexTriangles_[v]) {
      if (!alive_[t] || !contains(t, u))
        continue;
      if (sharedCount == 2)
        return false;
      shared[sharedCount] = t;
      for (std::uint32_t w : triangles_[t])
        if (w != u && w != v)
          opposite[sharedCount] = w;
      ++sharedCount;
    }
    if (sharedCount != 2 || opposite[0] == opposite[1])
      return false;
    // Link condition: u and v have only the two opposite corners in common.
    neighbours(u, nu_);
    neighbours(v, nv_);
    common_.clear();
    std::set_intersection(nu_.begin(), nu_.end(), nv_.begin(), nv_.end(),
                          std::back_inserter(common_));
    if (common_.size() != 2)
      return false;
    for (std::uint32_t w : opposite) {
      neighbours(w, nw_);
      if (nw_.size() <= 3)
        return false;
    }
    // No triangle that stays may turn over or collapse to a line.
    for (std::uint32_t x : {u, v}) {
      for (std::uint32_t t : vertexTriangles_[x]) {
        if (!alive_[t] || t == shared[0] || t == shared[1])
          continue;
        const auto& tri = triangles_[t];
        glm::dvec3 p[3], q[3];
        for (int k = 0; k < 3; ++k) {
          p[k] = positions_[tri[static_cast<std::size_t>(k)]];
          q[k] = tri[static_cast<std::size_t>(k)] == x ? target : p[k];
        }
        const glm::dvec3 before = glm::cross(p[1] - p[0], p[2] - p[0]);
        const glm::dvec3 after = glm::cross(q[1] - q[0], q[2] - q[0]);
        const double lb = glm::length(before), la = glm::length(after);
        if (!(la > 1e-12 * glm::dot(q[1] - q[0], q[1] - q[0])))
          return false;
        if (lb > 0.0 && glm::dot(before, after) < 0.2 * lb * la)
          return false;
      }
    }
    // Collapse.
    positions_[u] = target;
    quadrics_[u] += quadrics_[v];
    for (std::uint32_t t : shared) {
      alive_[t] = 0;
      --aliveCount_;
    }
    for (std::uint32_t t : vertexTriangles_[v]) {
      if (!alive_[t])
        continue;
      for (std::uint32_t& w : triangles_[t])
        if (w == v)
          w = u;
      vertexTriangles_[u].push_back(t);
    }
    vertexTriangles_[v].clear();
    vertexTriangles_[v].shrink_to_fit();
    auto& mine = vertexTriangles_[u];
    mine.erase(
        std::remove_if(mine.begin(), mine.end(), [&](std::uint32_t t) { return !alive_[t]; }),
        mine.end());
    for (std::uint32_t w : opposite) {
      auto& theirs = vertexTriangles_[w];
      theirs.erase(
          std::remove_if(theirs.begin(), theirs.end(), [&](std::uint32_t t) { return !alive_[t]; }),
          theirs.end());
    }
    ++version_[u];
    version_[v] = ~0u;  // no candidate matches a removed vertex
    neighbours(u, nu_);
    for (std::uint32_t w : nu_)
      if (!locked_[w])
        push(u, w);
    return true;
  }

  std::vector<glm::dvec3> positions_;
  std::vector<std::array<std::uint32_t, 3>> triangles_;
  std::vector<std::uint8_t> alive_;
  std::vector<std::vector<std::uint32_t>> vertexTriangles_;
  std::vector<Quadric> quadrics_;
  std::vector<std::uint32_t> version_;
  std::vector<std::uint8_t> locked_;
  std::size_t aliveCount_;
  std::priority_queue<Candidate, std::vector<Candidate>, std::greater<Candidate>> heap_;
  std::vector<std::uint32_t> nu_, nv_, nw_, common_;
};

}  // namespace

void decimateMesh(TriangleMesh& mesh, const DecimateOptions& options, TaskSpan task) {
  if (!(options.keep > 0.0 && options.keep <= 1.0))
    throw Error(
        ErrorCode::InvalidArgument,
        "the fraction of triangles to keep must be in (0, 1], not " + std::to_string(options.keep));
  const std::size_t count = mesh.triangles.size();
  const auto target =
      static_cast<std::size_t>(std::ceil(options.keep * static_cast<double>(count)));
  if (target >= count) {
    task.report(1.0);
    return;
  }
  Decimator decimator(mesh);
  decimator.run(target, task);
  task.throwIfCancelled();
  mesh = decimator.result();
  task.report(1.0);
}

}  // namespace fluxel

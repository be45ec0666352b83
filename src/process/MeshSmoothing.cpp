#include <algorithm>
#include <cstdint>
#include <vector>

#include <glm/geometric.hpp>

#include "core/Parallel.h"
#include "process/MeshProcessing.h"

namespace fluxel {

double meshArea(const TriangleMesh& mesh) {
  double area = 0.0;
  for (const auto& t : mesh.triangles) {
    const glm::dvec3 a(mesh.positions[t[0]]), b(mesh.positions[t[1]]), c(mesh.positions[t[2]]);
    area += 0.5 * glm::length(glm::cross(b - a, c - a));
  }
  return area;
}

double meshVolume(const TriangleMesh& mesh) {
  double volume = 0.0;
  for (const auto& t : mesh.triangles) {
    const glm::dvec3 a(mesh.positions[t[0]]), b(mesh.positions[t[1]]), c(mesh.positions[t[2]]);
    volume += glm::dot(a, glm::cross(b, c)) / 6.0;
  }
  return volume;
}

long eulerCharacteristic(const TriangleMesh& mesh) {
  std::vector<bool> used(mesh.positions.size(), false);
  std::vector<std::uint64_t> edges;
  edges.reserve(mesh.triangles.size() * 3);
  for (const auto& t : mesh.triangles) {
    for (std::size_t e = 0; e < 3; ++e) {
      used[t[e]] = true;
      const std::uint64_t a = t[e], b = t[(e + 1) % 3];
      edges.push_back((std::min(a, b) << 32) | std::max(a, b));
    }
  }
  std::sort(edges.begin(), edges.end());
  const auto distinct = std::unique(edges.begin(), edges.end()) - edges.begin();
  const long vertices = std::count(used.begin(), used.end(), true);
  return vertices - static_cast<long>(distinct) + static_cast<long>(mesh.triangles.size());
}

namespace {

// Each vertex's neighbours (the vertices it shares an edge with), as
// compressed rows: neighbours of v are list[first[v] .. first[v + 1]).
struct Neighbours {
  std::vector<std::uint32_t> first, list;
};

Neighbours neighbours(const TriangleMesh& mesh) {
  const std::size_t n = mesh.positions.size();
  Neighbours out;
  std::vector<std::uint32_t> count(n + 1, 0);
  for (const auto& t : mesh.triangles)
    for (std::uint32_t v : t)
      count[v + 1] += 2;
  for (std::size_t v = 0; v < n; ++v)
    count[v + 1] += count[v];
  std::vector<std::uint32_t> all(count[n]);
  std::vector<std::uint32_t> fill(count.begin(), count.end() - 1);
  for (const auto& t : mesh.triangles) {
    for (std::size_t e = 0; e < 3; ++e) {
      const std::uint32_t v = t[e];
      all[fill[v]++] = t[(e + 1) % 3];
      all[fill[v]++] = t[(e + 2) % 3];
    }
  }
  out.first.assign(n + 1, 0);
  out.list.reserve(all.size() / 2);
  for (std::size_t v = 0; v < n; ++v) {
    const auto begin = all.begin() + count[v], end = all.begin() + count[v + 1];
    std::sort(begin, end);
    const auto last = std::unique(begin, end);
    out.list.insert(out.list.end(), begin, last);
    out.first[v + 1] = static_cast<std::uint32_t>(out.list.size());
  }
  return out;
}

}  // namespace

void smoothMesh(TriangleMesh& mesh, const SmoothOptions& options, TaskSpan task) {
  if (mesh.triangles.empty() || options.iterations == 0) {
    task.report(1.0);
    return;
  }
  const Neighbours nb = neighbours(mesh);
  const std::size_t n = mesh.positions.size();
  std::vector<glm::vec3> from = mesh.positions, to(n);
  constexpr std::size_t kGrain = 16384;
  auto step = [&](double factor) {
    const float f = static_cast<float>(factor);
    parallelForBlocks(0, n, kGrain, options.threads, [&](std::size_t lo, std::size_t hi) {
      for (std::size_t v = lo; v < hi; ++v) {
        const std::uint32_t b = nb.first[v], e = nb.first[v + 1];
        if (b == e) {
          to[v] = from[v];
          continue;
        }
        glm::vec3 sum(0.0f);
        for (std::uint32_t k = b; k < e; ++k)
          sum += from[nb.list[k]];
        const glm::vec3 mean = sum / static_cast<float>(e - b);
        to[v] = from[v] + f * (mean - from[v]);
      }
    });
    std::swap(from, to);
  };
  for (std::size_t i = 0; i < options.iterations; ++i) {
    task.throwIfCancelled();
    step(options.lambda);
    step(options.mu);
    task.report(static_cast<double>(i + 1) / static_cast<double>(options.iterations + 1));
  }
  mesh.positions = std::move(from);
  computeNormals(mesh);
  mesh.id = nextMeshId();
  task.report(1.0);
}

}  // namespace fluxel

#include "process/Isosurface.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <new>
#include <stdexcept>
#include <type_traits>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>
#include <glm/vector_relational.hpp>

#include "core/Error.h"
#include "core/Parallel.h"

// The grid is the volume with one layer of outside voxels around it: padded
// index c = i + 1 for voxel i, so cubes run from voxel -1 to n - 1 along
// each axis and every crossed edge has a voxel of the volume at one end.
// Cube layer k lies between z slices k and k + 1 (k from -1 to nz - 1);
// consecutive layers form slabs, one work item each. A slab owns the
// vertices on the x and y edges of its layers' bottom slices and on their
// z edges, numbered in the order they are made: slice k's x edges then y
// edges row by row, layer k's z edges, slice k + 1's, and so on. The slice
// on top of a slab is the next slab's first, so its vertices are the first
// of the next slab, in the same order. Two passes: the first counts each
// slab's vertices and triangles, the second writes them in place at the
// slab's offsets, so the vertices of the slice on top are found by their
// rank after the next slab's offset. Edge crossings are found eight voxels
// at a time (bytes of inside flags, compared as 64-bit words) and each is
// interpolated once, by its owner.

namespace fluxel {

namespace {

constexpr double kEdgeMargin = 1.0 / 256.0;
constexpr std::size_t kSlack = 16;  // bytes after a flag slice, for 8-byte loads

std::uint64_t load64(const std::uint8_t* p) {
  std::uint64_t v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// Bytes 0..n-1 of a word (little-endian byte order).
// The number of bytes set in a word of 0/1 bytes.
std::size_t byteCount(std::uint64_t v) {
  return static_cast<std::size_t>((v * 0x0101010101010101u) >> 56);
}

std::uint64_t lowBytes(std::size_t n) {
  return n >= 8 ? ~std::uint64_t{0} : (std::uint64_t{1} << (8 * n)) - 1;
}

// Where a slab writes: the mesh's arrays, its cursors in them, and the
// first vertex of the next slab.
struct SlabOutput {
  glm::vec3* positions = nullptr;
  glm::vec3* normals = nullptr;
  std::array<std::uint32_t, 3>* triangles = nullptr;
  std::uint32_t vertex = 0, next = 0;
  std::size_t triangle = 0;
};

struct SlabCount {
  std::size_t vertices = 0, triangles = 0;
};

// The inside test of one voxel type.
template <typename T>
struct InsideTest {
  bool label = false;
  double level = 0.0;  // the threshold, or the label
  T min{}, equal{};    // integers: inside when v >= min, or v == equal
  bool none = false;   // no value of T is inside
  bool operator()(T v) const {
    if constexpr (std::is_floating_point_v<T>) {
      return label ? v == static_cast<T>(level) : v >= static_cast<T>(level);
    } else {
      return !none && (label ? v == equal : v >= min);
    }
  }
};

template <typename T>
InsideTest<T> makeInsideTest(const IsosurfaceOptions& o) {
  InsideTest<T> test;
  test.label = o.label.has_value();
  test.level = o.label.value_or(o.threshold);
  if constexpr (!std::is_floating_point_v<T>) {
    constexpr double lo = std::numeric_limits<T>::min(), hi = std::numeric_limits<T>::max();
    if (test.label) {
      test.none = test.level != std::floor(test.level) || test.level < lo || test.level > hi;
      if (!test.none)
        test.equal = static_cast<T>(test.level);
    } else {
      const double at = std::ceil(test.level);
      test.none = !(at <= hi);  // also NaN
      test.min = static_cast<T>(std::clamp(at, lo, hi));
    }
  }
  return test;
}

template <typename T>
class Extractor {
 public:
  Extractor(const Volume& volume, const IsosurfaceOptions& options)
      : data_(volume.voxels<T>().data()),
        nx_(volume.extent().x),
        ny_(volume.extent().y),
        nz_(volume.extent().z),
        sx_(nx_ + 2),
        sy_(ny_ + 2),
        inside_(makeInsideTest<T>(options)),
        gradientNormals_(!options.label) {
    const glm::dmat4& m = options.voxelToWorld;
    linear_ = glm::dmat3(m);
    offset_ = glm::dvec3(m[3]);
    normalMatrix_ = glm::transpose(glm::inverse(linear_));
    flips_ = glm::determinant(linear_) < 0.0;
  }

  // Layers [k0, k1) of the padded grid's cube layers (-1 .. nz - 1): the
  // vertices and triangles they make.
  SlabCount count(long k0, long k1, const TaskSpan& task) const {
    const std::size_t plane = sx_ * sy_;
    std::vector<std::uint8_t> flags0(plane + kSlack, 0), flags1(plane + kSlack, 0);
    std::vector<std::uint8_t> rows0(sy_, 0), rows1(sy_, 0);
    const auto& cases = isosurfaceCases();
    SlabCount n;
    flagSlice(k0, flags0.data(), rows0.data());
    n.vertices += sliceCrossings(flags0.data(), rows0.data());
    for (long k = k0; k < k1; ++k) {
      task.throwIfCancelled();
      flagSlice(k + 1, flags1.data(), rows1.data());
      n.vertices += zCrossings(flags0.data(), flags1.data(), rows0.data(), rows1.data());
      if (k + 1 < k1)
        n.vertices += sliceCrossings(flags1.data(), rows1.data());
      forMixedCubes(flags0.data(), flags1.data(), rows0.data(), rows1.data(),
                    [&](std::size_t, int code) {
                      n.triangles += cases[static_cast<std::size_t>(code)].triangleCount;
                    });
      std::swap(flags0, flags1);
      std::swap(rows0, rows1);
    }
    return n;
  }

  // Writes what count() counted for the same layers.
  void write(long k0, long k1, SlabOutput& out, const TaskSpan& task) const {
    const std::size_t plane = sx_ * sy_;
    std::vector<std::uint8_t> flags0(plane + kSlack, 0), flags1(plane + kSlack, 0);
    std::vector<std::uint8_t> rows0(sy_, 0), rows1(sy_, 0);
    std::unique_ptr<std::uint32_t[]> x0(new std::uint32_t[plane]), y0(new std::uint32_t[plane]),
        x1(new std::uint32_t[plane]), y1(new std::uint32_t[plane]), z(new std::uint32_t[plane]);
    flagSlice(k0, flags0.data(), rows0.data());
    sliceVertices(k0, flags0.data(), rows0.data(), x0.get(), y0.get(), out, true);
    for (long k = k0; k < k1; ++k) {
      task.throwIfCancelled();
      flagSlice(k + 1, flags1.data(), rows1.data());
      zVertices(k, flags0.data(), flags1.data(), rows0.data(), rows1.data(), z.get(), out);
      sliceVertices(k + 1, flags1.data(), rows1.data(), x1.get(), y1.get(), out, k + 1 < k1);
      const std::uint32_t* maps[5] = {x0.get(), x1.get(), y0.get(), y1.get(), z.get()};
      layerTriangles(flags0.data(), flags1.data(), rows0.data(), rows1.data(), maps, out);
      std::swap(flags0, flags1);
      std::swap(rows0, rows1);
      std::swap(x0, x1);
      std::swap(y0, y1);
    }
  }

  bool gradientNormals() const { return gradientNormals_; }

 private:
  T at(std::size_t i, std::size_t j, std::size_t k) const { return data_[(k * ny_ + j) * nx_ + i]; }

  // Inside flags of slice k (zero outside the volume), and for each padded
  // row whether any voxel of it is inside.
  void flagSlice(long k, std::uint8_t* flags, std::uint8_t* rows) const {
    std::fill(rows, rows + sy_, std::uint8_t{0});
    if (k < 0 || k >= static_cast<long>(nz_)) {
      std::fill(flags, flags + sx_ * sy_, std::uint8_t{0});
      return;
    }
    const std::size_t kk = static_cast<std::size_t>(k);
    for (std::size_t j = 0; j < ny_; ++j) {
      const T* src = data_ + (kk * ny_ + j) * nx_;
      std::uint8_t* dst = flags + (j + 1) * sx_ + 1;
      std::uint8_t any = 0;
      for (std::size_t i = 0; i < nx_; ++i) {
        dst[i] = inside_(src[i]) ? 1 : 0;
        any |= dst[i];
      }
      rows[j + 1] = any;
    }
  }

  // Gradient at voxel (i, j, k) by central differences (one-sided at the
  // border), in voxel units.
  glm::dvec3 gradient(std::size_t i, std::size_t j, std::size_t k) const {
    const T* p = data_ + (k * ny_ + j) * nx_ + i;
    auto d = [p](std::size_t c, std::size_t n, std::ptrdiff_t step) {
      if (c > 0 && c + 1 < n)
        return 0.5 * (static_cast<double>(p[step]) - static_cast<double>(p[-step]));
      if (n < 2)
        return 0.0;
      return c == 0 ? static_cast<double>(p[step]) - static_cast<double>(p[0])
                    : static_cast<double>(p[0]) - static_cast<double>(p[-step]);
    };
    return {d(i, nx_, 1), d(j, ny_, static_cast<std::ptrdiff_t>(nx_)),
            d(k, nz_, static_cast<std::ptrdiff_t>(nx_ * ny_))};
  }

  // The vertex on the edge from padded point (c, r) of slice k one step
  // along `axis`; exactly one of its ends is inside.
  void addVertex(std::size_t c, std::size_t r, long k, int axis, SlabOutput& out) const {
    const long a[3] = {static_cast<long>(c) - 1, static_cast<long>(r) - 1, k};
    const long n[3] = {static_cast<long>(nx_), static_cast<long>(ny_), static_cast<long>(nz_)};
    // The other axes are inside the volume (an edge with an outside end
    // there has no inside end); along `axis`, a or its successor may not be.
    const bool aIn = a[axis] >= 0, bIn = a[axis] + 1 < n[axis];
    double t = 0.5;
    glm::dvec3 normal(0.0);
    bool aInside = false;
    if (aIn && bIn) {
      const std::size_t ai = static_cast<std::size_t>(a[0]), aj = static_cast<std::size_t>(a[1]),
                        ak = static_cast<std::size_t>(a[2]);
      const std::size_t bi = ai + (axis == 0), bj = aj + (axis == 1), bk = ak + (axis == 2);
      const T va = at(ai, aj, ak), vb = at(bi, bj, bk);
      aInside = inside_(va);
      if (!inside_.label) {
        t = std::clamp((inside_.level - static_cast<double>(va)) /
                           (static_cast<double>(vb) - static_cast<double>(va)),
                       kEdgeMargin, 1.0 - kEdgeMargin);
        if (!std::isfinite(t))
          t = 0.5;
        normal = -((1.0 - t) * gradient(ai, aj, ak) + t * gradient(bi, bj, bk));
      }
    } else {
      aInside = aIn;  // the end in the volume is the inside one
    }
    if (!(glm::dot(normal, normal) > 1e-24)) {
      // Toward the outside end: outward.
      normal = glm::dvec3(0.0);
      normal[axis] = aInside ? 1.0 : -1.0;
    }
    glm::dvec3 p(static_cast<double>(a[0]), static_cast<double>(a[1]), static_cast<double>(a[2]));
    p[axis] += t;
    out.positions[out.vertex] = glm::vec3(linear_ * p + offset_);
    out.normals[out.vertex] = glm::vec3(glm::normalize(normalMatrix_ * normal));
    ++out.vertex;
  }

  // Crossed x and y edges of a slice, as sliceVertices walks them.
  template <typename Visit>
  void forSliceCrossings(const std::uint8_t* flags, const std::uint8_t* rows, Visit&& visit) const {
    for (std::size_t r = 0; r + 1 < sy_; ++r) {
      for (int axis = 0; axis < 2; ++axis) {
        if (!rows[r] && !(axis == 1 && rows[r + 1]))
          continue;
        const std::uint8_t* row = flags + r * sx_;
        const std::uint8_t* other = axis == 0 ? row + 1 : row + sx_;
        for (std::size_t c = 0; c <= nx_; c += 8)
          visit(r, c, axis, (load64(row + c) ^ load64(other + c)) & lowBytes(nx_ + 1 - c));
      }
    }
  }

  std::size_t sliceCrossings(const std::uint8_t* flags, const std::uint8_t* rows) const {
    std::size_t n = 0;
    forSliceCrossings(flags, rows, [&](std::size_t, std::size_t, int, std::uint64_t diff) {
      n += byteCount(diff);
    });
    return n;
  }

  // Vertices of slice k's x and y edges and their indices into the maps:
  // made here when `owned`, else the next slab's, by rank.
  void sliceVertices(long k, const std::uint8_t* flags, const std::uint8_t* rows, std::uint32_t* xs,
                     std::uint32_t* ys, SlabOutput& out, bool owned) const {
    std::uint32_t rank = out.next;
    forSliceCrossings(flags, rows, [&](std::size_t r, std::size_t c, int axis, std::uint64_t diff) {
      std::uint32_t* map = (axis == 0 ? xs : ys) + r * sx_;
      while (diff != 0) {
        const std::size_t cc = c + static_cast<std::size_t>(std::countr_zero(diff)) / 8;
        diff &= diff - 1;
        if (owned) {
          map[cc] = out.vertex;
          addVertex(cc, r, k, axis, out);
        } else {
          map[cc] = rank++;
        }
      }
    });
  }

  template <typename Visit>
  void forZCrossings(const std::uint8_t* f0, const std::uint8_t* f1, const std::uint8_t* rows0,
                     const std::uint8_t* rows1, Visit&& visit) const {
    for (std::size_t r = 1; r + 1 < sy_; ++r) {
      if (!rows0[r] && !rows1[r])
        continue;
      for (std::size_t c = 0; c <= nx_; c += 8)
        visit(r, c, (load64(f0 + r * sx_ + c) ^ load64(f1 + r * sx_ + c)) & lowBytes(nx_ + 1 - c));
    }
  }

  std::size_t zCrossings(const std::uint8_t* f0, const std::uint8_t* f1, const std::uint8_t* rows0,
                         const std::uint8_t* rows1) const {
    std::size_t n = 0;
    forZCrossings(f0, f1, rows0, rows1,
                  [&](std::size_t, std::size_t, std::uint64_t diff) { n += byteCount(diff); });
    return n;
  }

  void zVertices(long k, const std::uint8_t* f0, const std::uint8_t* f1, const std::uint8_t* rows0,
                 const std::uint8_t* rows1, std::uint32_t* zs, SlabOutput& out) const {
    forZCrossings(f0, f1, rows0, rows1, [&](std::size_t r, std::size_t c, std::uint64_t diff) {
      while (diff != 0) {
        const std::size_t cc = c + static_cast<std::size_t>(std::countr_zero(diff)) / 8;
        diff &= diff - 1;
        zs[r * sx_ + cc] = out.vertex;
        addVertex(cc, r, k, 2, out);
      }
    });
  }

  // Calls visit(p, code) for every cube between two slices with corners on
  // both sides: p the padded index of its corner 0, code its case.
  template <typename Visit>
  void forMixedCubes(const std::uint8_t* f0, const std::uint8_t* f1, const std::uint8_t* rows0,
                     const std::uint8_t* rows1, Visit&& visit) const {
    for (std::size_t r = 0; r + 1 < sy_; ++r) {
      if (!rows0[r] && !rows0[r + 1] && !rows1[r] && !rows1[r + 1])
        continue;
      const std::uint8_t* a = f0 + r * sx_;
      const std::uint8_t* b = f1 + r * sx_;
      for (std::size_t c = 0; c <= nx_; c += 8) {
        const std::uint64_t w[8] = {
            load64(a + c), load64(a + c + 1), load64(a + c + sx_), load64(a + c + sx_ + 1),
            load64(b + c), load64(b + c + 1), load64(b + c + sx_), load64(b + c + sx_ + 1)};
        // Flags are 0 or 1 in each byte: word k shifted by k puts corner k's
        // flag in bit k of each cube's byte, which is then the cube's case.
        std::uint64_t any = 0, all = ~std::uint64_t{0}, codes = 0;
        for (int k = 0; k < 8; ++k) {
          any |= w[k];
          all &= w[k];
          codes |= w[k] << k;
        }
        std::uint64_t mixed = (any & ~all) & lowBytes(nx_ + 1 - c);
        while (mixed != 0) {
          const int byte = std::countr_zero(mixed) / 8;
          mixed &= mixed - 1;
          const int code = static_cast<int>((codes >> (8 * byte)) & 0xFFu);
          visit(r * sx_ + c + static_cast<std::size_t>(byte), code);
        }
      }
    }
  }

  // The triangles of the cubes between two slices. maps: x edges of the
  // bottom and top slice, y edges of both, z edges.
  void layerTriangles(const std::uint8_t* f0, const std::uint8_t* f1, const std::uint8_t* rows0,
                      const std::uint8_t* rows1, const std::uint32_t* const* maps,
                      SlabOutput& out) const {
    const auto& cases = isosurfaceCases();
    const std::ptrdiff_t s = static_cast<std::ptrdiff_t>(sx_);
    // Each cube edge: which map, and the offset from the cube's corner 0.
    const int map[12] = {0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 4, 4};
    const std::ptrdiff_t offset[12] = {0, s, 0, s, 0, 1, 0, 1, 0, 1, s, s + 1};
    forMixedCubes(f0, f1, rows0, rows1, [&](std::size_t p, int code) {
      const IsosurfaceCase& cube = cases[static_cast<std::size_t>(code)];
      for (std::uint8_t t = 0; t < cube.triangleCount; ++t) {
        std::array<std::uint32_t, 3>& tri = out.triangles[out.triangle++];
        for (std::size_t v = 0; v < 3; ++v) {
          const int e = cube.triangles[t][v];
          tri[v] = maps[map[e]][static_cast<std::ptrdiff_t>(p) + offset[e]];
        }
        if (flips_)
          std::swap(tri[1], tri[2]);
      }
    });
  }

  const T* data_;
  std::size_t nx_, ny_, nz_, sx_, sy_;
  InsideTest<T> inside_;
  bool gradientNormals_;
  glm::dmat3 linear_{1.0}, normalMatrix_{1.0};
  glm::dvec3 offset_{0.0};
  bool flips_ = false;
};

template <typename T>
TriangleMesh extract(const Volume& volume, const IsosurfaceOptions& options, TaskSpan task) {
  const Extractor<T> extractor(volume, options);
  const long layers = static_cast<long>(volume.extent().z) + 1;
  const unsigned threads = resolveThreads(options.threads, static_cast<std::size_t>(layers));
  const long perSlab = std::clamp<long>(layers / (4 * static_cast<long>(threads)), 2, 16);
  const std::size_t slabs = static_cast<std::size_t>((layers + perSlab - 1) / perSlab);
  auto range = [&](std::size_t slab) {
    const long k0 = -1 + static_cast<long>(slab) * perSlab;
    return std::pair<long, long>(k0, std::min(k0 + perSlab, layers - 1));
  };
  std::vector<SlabCount> counts(slabs);
  TaskSteps counting(task.part(0.0, 0.3), slabs);
  parallelFor(0, slabs, threads, [&](std::size_t s) {
    counting.begin();
    const auto [k0, k1] = range(s);
    counts[s] = extractor.count(k0, k1, task);
    counting.finish();
  });
  std::vector<std::size_t> vertexAt(slabs + 1, 0), triangleAt(slabs + 1, 0);
  for (std::size_t s = 0; s < slabs; ++s) {
    vertexAt[s + 1] = vertexAt[s] + counts[s].vertices;
    triangleAt[s + 1] = triangleAt[s] + counts[s].triangles;
  }
  if (vertexAt[slabs] > std::numeric_limits<std::uint32_t>::max())
    throw Error(ErrorCode::TooLarge, "the surface has more than 2^32 vertices");
  TriangleMesh mesh;
  mesh.positions.resize(vertexAt[slabs]);
  mesh.normals.resize(vertexAt[slabs]);
  mesh.triangles.resize(triangleAt[slabs]);
  TaskSteps writing(task.part(0.3, 0.95), slabs);
  parallelFor(0, slabs, threads, [&](std::size_t s) {
    writing.begin();
    SlabOutput out;
    out.positions = mesh.positions.data();
    out.normals = mesh.normals.data();
    out.triangles = mesh.triangles.data();
    out.vertex = static_cast<std::uint32_t>(vertexAt[s]);
    out.next = static_cast<std::uint32_t>(vertexAt[s + 1]);
    out.triangle = triangleAt[s];
    const auto [k0, k1] = range(s);
    extractor.write(k0, k1, out, task);
    if (out.vertex != vertexAt[s + 1] || out.triangle != triangleAt[s + 1])
      throw std::logic_error("isosurface: a slab made other counts than it counted");
    writing.finish();
  });
  if (!extractor.gradientNormals())
    computeNormals(mesh);
  task.report(1.0);
  return mesh;
}

}  // namespace

TriangleMesh isosurface(const Volume& volume, const IsosurfaceOptions& options, TaskSpan task) {
  if (volume.empty() || volume.voxelCount() == 0)
    return {};
  try {
    TriangleMesh mesh;
    visitVoxelType(volume.type(),
                   [&](auto tag) { mesh = extract<decltype(tag)>(volume, options, task); });
    return mesh;
  } catch (const std::bad_alloc&) {
    throw Error(ErrorCode::TooLarge, "the surface needs more memory than is available");
  }
}

}  // namespace fluxel

#include "process/Isosurface.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <new>
#include <type_traits>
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
// of the next slab, in the same order: the slab refers to them by their
// rank there (kNext), and the final copy adds the next slab's offset.
// Edge crossings are found eight voxels at a time (bytes of inside flags,
// compared as 64-bit words) and each is interpolated once, by its owner.

namespace fluxel {

namespace {

constexpr double kEdgeMargin = 1.0 / 256.0;
constexpr std::uint32_t kNext = 0x80000000u;
constexpr std::size_t kSlack = 16;  // bytes after a flag slice, for 8-byte loads

std::uint64_t load64(const std::uint8_t* p) {
  std::uint64_t v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// Bytes 0..n-1 of a word (little-endian byte order).
std::uint64_t lowBytes(std::size_t n) {
  return n >= 8 ? ~std::uint64_t{0} : (std::uint64_t{1} << (8 * n)) - 1;
}

struct SlabMesh {
  std::vector<glm::vec3> positions, normals;
  std::vector<std::array<std::uint32_t, 3>> triangles;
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

  // Layers [k0, k1) of the padded grid's cube layers (-1 .. nz - 1).
  SlabMesh slab(long k0, long k1, const TaskSpan& task) const {
    const std::size_t plane = sx_ * sy_;
    std::vector<std::uint8_t> flags0(plane + kSlack, 0), flags1(plane + kSlack, 0);
    std::vector<std::uint8_t> rows0(sy_, 0), rows1(sy_, 0);
    std::unique_ptr<std::uint32_t[]> x0(new std::uint32_t[plane]), y0(new std::uint32_t[plane]),
        x1(new std::uint32_t[plane]), y1(new std::uint32_t[plane]), z(new std::uint32_t[plane]);
    SlabMesh out;
    std::uint32_t nextRank = 0;
    flagSlice(k0, flags0.data(), rows0.data());
    sliceVertices(k0, flags0.data(), rows0.data(), x0.get(), y0.get(), &out, nullptr);
    for (long k = k0; k < k1; ++k) {
      task.throwIfCancelled();
      flagSlice(k + 1, flags1.data(), rows1.data());
      zVertices(k, flags0.data(), flags1.data(), rows0.data(), rows1.data(), z.get(), out);
      sliceVertices(k + 1, flags1.data(), rows1.data(), x1.get(), y1.get(),
                    k + 1 < k1 ? &out : nullptr, &nextRank);
      const std::uint32_t* maps[5] = {x0.get(), x1.get(), y0.get(), y1.get(), z.get()};
      layerTriangles(flags0.data(), flags1.data(), rows0.data(), rows1.data(), maps, out);
      std::swap(flags0, flags1);
      std::swap(rows0, rows1);
      std::swap(x0, x1);
      std::swap(y0, y1);
    }
    if (out.positions.size() >= kNext || nextRank >= kNext)
      throw Error(ErrorCode::TooLarge, "the surface has too many vertices");
    return out;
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
    auto diff = [&](std::size_t n, std::size_t c, auto value) {
      if (n < 2)
        return 0.0;
      const std::size_t lo = c == 0 ? 0 : c - 1, hi = c + 1 == n ? c : c + 1;
      return (static_cast<double>(value(hi)) - static_cast<double>(value(lo))) /
             static_cast<double>(hi - lo);
    };
    return {diff(nx_, i, [&](std::size_t x) { return at(x, j, k); }),
            diff(ny_, j, [&](std::size_t y) { return at(i, y, k); }),
            diff(nz_, k, [&](std::size_t z) { return at(i, j, z); })};
  }

  // The vertex on the edge from padded point a (c, r, k) one step along
  // `axis`; exactly one of its ends is inside.
  void addVertex(std::size_t c, std::size_t r, long k, int axis, SlabMesh& out) const {
    glm::dvec3 a(static_cast<double>(c) - 1.0, static_cast<double>(r) - 1.0,
                 static_cast<double>(k));
    glm::dvec3 b = a;
    b[axis] += 1.0;
    const glm::dvec3 lo(0.0), hi(static_cast<double>(nx_ - 1), static_cast<double>(ny_ - 1),
                                 static_cast<double>(nz_ - 1));
    const bool aIn = glm::all(glm::greaterThanEqual(a, lo)) && glm::all(glm::lessThanEqual(a, hi));
    const bool bIn = glm::all(glm::greaterThanEqual(b, lo)) && glm::all(glm::lessThanEqual(b, hi));
    double t = 0.5;
    glm::dvec3 normal(0.0);
    if (aIn && bIn) {
      const std::size_t ai = static_cast<std::size_t>(a.x), aj = static_cast<std::size_t>(a.y),
                        ak = static_cast<std::size_t>(a.z);
      const std::size_t bi = static_cast<std::size_t>(b.x), bj = static_cast<std::size_t>(b.y),
                        bk = static_cast<std::size_t>(b.z);
      if (!inside_.label) {
        const double va = static_cast<double>(at(ai, aj, ak));
        const double vb = static_cast<double>(at(bi, bj, bk));
        t = std::clamp((inside_.level - va) / (vb - va), kEdgeMargin, 1.0 - kEdgeMargin);
        if (!std::isfinite(t))
          t = 0.5;
      }
      if (gradientNormals_)
        normal = -((1.0 - t) * gradient(ai, aj, ak) + t * gradient(bi, bj, bk));
    }
    if (!(glm::dot(normal, normal) > 1e-24)) {
      // Toward the outside end: outward.
      const bool aInside =
          aIn && inside_(at(static_cast<std::size_t>(a.x), static_cast<std::size_t>(a.y),
                            static_cast<std::size_t>(a.z)));
      normal = glm::dvec3(0.0);
      normal[axis] = aInside ? 1.0 : -1.0;
    }
    const glm::dvec3 p = a + t * (b - a);
    out.positions.emplace_back(linear_ * p + offset_);
    out.normals.emplace_back(glm::normalize(normalMatrix_ * normal));
  }

  // Vertices of slice k's x and y edges, their indices into maps (owned),
  // or, with no `out`, ranks in the next slab (kNext | rank).
  void sliceVertices(long k, const std::uint8_t* flags, const std::uint8_t* rows, std::uint32_t* xs,
                     std::uint32_t* ys, SlabMesh* out, std::uint32_t* rank) const {
    for (std::size_t r = 0; r + 1 < sy_; ++r) {
      for (int axis = 0; axis < 2; ++axis) {
        if (!rows[r] && !(axis == 1 && rows[r + 1]))
          continue;
        const std::uint8_t* row = flags + r * sx_;
        const std::uint8_t* other = axis == 0 ? row + 1 : row + sx_;
        std::uint32_t* map = (axis == 0 ? xs : ys) + r * sx_;
        for (std::size_t c = 0; c <= nx_; c += 8) {
          std::uint64_t diff = (load64(row + c) ^ load64(other + c)) & lowBytes(nx_ + 1 - c);
          while (diff != 0) {
            const std::size_t cc = c + static_cast<std::size_t>(std::countr_zero(diff)) / 8;
            diff &= diff - 1;
            if (out != nullptr) {
              map[cc] = static_cast<std::uint32_t>(out->positions.size());
              addVertex(cc, r, k, axis, *out);
            } else {
              map[cc] = kNext | (*rank)++;
            }
          }
        }
      }
    }
  }

  void zVertices(long k, const std::uint8_t* f0, const std::uint8_t* f1, const std::uint8_t* rows0,
                 const std::uint8_t* rows1, std::uint32_t* zs, SlabMesh& out) const {
    for (std::size_t r = 1; r + 1 < sy_; ++r) {
      if (!rows0[r] && !rows1[r])
        continue;
      for (std::size_t c = 0; c <= nx_; c += 8) {
        std::uint64_t diff =
            (load64(f0 + r * sx_ + c) ^ load64(f1 + r * sx_ + c)) & lowBytes(nx_ + 1 - c);
        while (diff != 0) {
          const std::size_t cc = c + static_cast<std::size_t>(std::countr_zero(diff)) / 8;
          diff &= diff - 1;
          zs[r * sx_ + cc] = static_cast<std::uint32_t>(out.positions.size());
          addVertex(cc, r, k, 2, out);
        }
      }
    }
  }

  // The triangles of the cubes between two slices. maps: x edges of the
  // bottom and top slice, y edges of both, z edges.
  void layerTriangles(const std::uint8_t* f0, const std::uint8_t* f1, const std::uint8_t* rows0,
                      const std::uint8_t* rows1, const std::uint32_t* const* maps,
                      SlabMesh& out) const {
    const auto& cases = isosurfaceCases();
    const std::ptrdiff_t s = static_cast<std::ptrdiff_t>(sx_);
    // Each cube edge: which map, and the offset from the cube's corner 0.
    const int map[12] = {0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 4, 4};
    const std::ptrdiff_t offset[12] = {0, s, 0, s, 0, 1, 0, 1, 0, 1, s, s + 1};
    for (std::size_t r = 0; r + 1 < sy_; ++r) {
      if (!rows0[r] && !rows0[r + 1] && !rows1[r] && !rows1[r + 1])
        continue;
      const std::uint8_t* a = f0 + r * sx_;
      const std::uint8_t* b = f1 + r * sx_;
      for (std::size_t c = 0; c <= nx_; c += 8) {
        const std::uint64_t w[8] = {
            load64(a + c), load64(a + c + 1), load64(a + c + sx_), load64(a + c + sx_ + 1),
            load64(b + c), load64(b + c + 1), load64(b + c + sx_), load64(b + c + sx_ + 1)};
        std::uint64_t any = 0, all = ~std::uint64_t{0};
        for (std::uint64_t v : w) {
          any |= v;
          all &= v;
        }
        std::uint64_t mixed = (any & ~all) & lowBytes(nx_ + 1 - c);
        while (mixed != 0) {
          const int byte = std::countr_zero(mixed) / 8;
          mixed &= mixed - 1;
          int code = 0;
          for (int corner = 0; corner < 8; ++corner)
            code |= static_cast<int>((w[corner] >> (8 * byte)) & 1u) << corner;
          const std::size_t p = r * sx_ + c + static_cast<std::size_t>(byte);
          const IsosurfaceCase& cube = cases[static_cast<std::size_t>(code)];
          for (std::uint8_t t = 0; t < cube.triangleCount; ++t) {
            std::array<std::uint32_t, 3> tri;
            for (int v = 0; v < 3; ++v) {
              const int e = cube.triangles[t][static_cast<std::size_t>(v)];
              tri[static_cast<std::size_t>(v)] =
                  maps[map[e]][static_cast<std::ptrdiff_t>(p) + offset[e]];
            }
            if (flips_)
              std::swap(tri[1], tri[2]);
            out.triangles.push_back(tri);
          }
        }
      }
    }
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
  std::vector<SlabMesh> parts(slabs);
  TaskSteps steps(task.part(0.0, 0.9), slabs);
  parallelFor(0, slabs, threads, [&](std::size_t s) {
    steps.begin();
    const long k0 = -1 + static_cast<long>(s) * perSlab;
    parts[s] = extractor.slab(k0, std::min(k0 + perSlab, layers - 1), task);
    steps.finish();
  });

  std::vector<std::size_t> vertexAt(slabs + 1, 0), triangleAt(slabs + 1, 0);
  for (std::size_t s = 0; s < slabs; ++s) {
    vertexAt[s + 1] = vertexAt[s] + parts[s].positions.size();
    triangleAt[s + 1] = triangleAt[s] + parts[s].triangles.size();
  }
  if (vertexAt[slabs] > std::numeric_limits<std::uint32_t>::max())
    throw Error(ErrorCode::TooLarge, "the surface has more than 2^32 vertices");
  TriangleMesh mesh;
  mesh.positions.resize(vertexAt[slabs]);
  mesh.normals.resize(vertexAt[slabs]);
  mesh.triangles.resize(triangleAt[slabs]);
  parallelFor(0, slabs, threads, [&](std::size_t s) {
    SlabMesh& part = parts[s];
    std::copy(part.positions.begin(), part.positions.end(),
              mesh.positions.begin() + static_cast<std::ptrdiff_t>(vertexAt[s]));
    std::copy(part.normals.begin(), part.normals.end(),
              mesh.normals.begin() + static_cast<std::ptrdiff_t>(vertexAt[s]));
    const std::uint32_t own = static_cast<std::uint32_t>(vertexAt[s]);
    const std::uint32_t next = static_cast<std::uint32_t>(vertexAt[s + 1]);
    auto* dst = mesh.triangles.data() + triangleAt[s];
    for (const auto& t : part.triangles) {
      for (std::size_t v = 0; v < 3; ++v)
        (*dst)[v] = (t[v] & kNext) != 0 ? next + (t[v] & ~kNext) : own + t[v];
      ++dst;
    }
    part = SlabMesh();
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

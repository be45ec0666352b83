#include "render/cpu/MarchVolume.h"

#include <algorithm>
#include <cstring>
#include <limits>
#include <new>
#include <string>
#include <vector>

#include "core/Error.h"
#include "core/Parallel.h"

namespace fluxel {

MarchVolume::MarchVolume(std::vector<const Volume*> volumes) : volumes_(std::move(volumes)) {
  if (volumes_.empty() || volumes_.size() > kLanes)
    throw Error(ErrorCode::InvalidArgument, "a march volume holds one to four channels");
  type_ = storedVoxelType(volumes_);
  const Extent e = volumes_[0]->extent();
  padded_ = {e.x + 2 * kBorder, e.y + 2 * kBorder, e.z + 2 * kBorder};
  const std::size_t voxels = padded_[0] * padded_[1] * padded_[2];
  const std::size_t bytes = voxels * kLanes * bytesPerVoxel(type_);
  try {
    storage_ = allocateLarge(bytes);  // every value is written
  } catch (const std::bad_alloc&) {
    throw Error(ErrorCode::TooLarge,
                "not enough memory for the CPU ray caster's copy of the "
                "volume (" +
                    std::to_string(bytes >> 20) + " MiB)");
  }
  const bool convert = type_ == VoxelType::Float32;
  visitVoxelType(type_, [&](auto tag) {
    using T = decltype(tag);
    T* out = reinterpret_cast<T*>(storage_.get());
    parallelFor(0, padded_[2], 0, [&](std::size_t pz) {
      const std::size_t z = std::clamp<std::ptrdiff_t>(
          static_cast<std::ptrdiff_t>(pz) - static_cast<std::ptrdiff_t>(kBorder), 0,
          static_cast<std::ptrdiff_t>(e.z) - 1);
      for (std::size_t c = 0; c < volumes_.size(); ++c) {
        const Volume& v = *volumes_[c];
        visitVoxelType(v.type(), [&](auto sourceTag) {
          using S = decltype(sourceTag);
          const S* src = reinterpret_cast<const S*>(v.bytes().data());
          const float norm = textureNormalization(v.type());
          for (std::size_t py = 0; py < padded_[1]; ++py) {
            const std::size_t y = std::clamp<std::ptrdiff_t>(
                static_cast<std::ptrdiff_t>(py) - static_cast<std::ptrdiff_t>(kBorder), 0,
                static_cast<std::ptrdiff_t>(e.y) - 1);
            const S* line = src + (z * e.y + y) * e.x;
            T* dst = out + ((pz * padded_[1] + py) * padded_[0]) * kLanes + c;
            auto put = [&](std::size_t px, std::size_t x) {
              if (convert)
                dst[px * kLanes] = static_cast<T>(static_cast<float>(line[x]) * norm);
              else
                dst[px * kLanes] = static_cast<T>(line[x]);
            };
            for (std::size_t px = 0; px < kBorder; ++px)
              put(px, 0);
            for (std::size_t x = 0; x < e.x; ++x)
              put(x + kBorder, x);
            for (std::size_t px = e.x + kBorder; px < padded_[0]; ++px)
              put(px, e.x - 1);
          }
        });
      }
      for (std::size_t c = volumes_.size(); c < kLanes; ++c) {  // unused lanes
        T* slice = out + pz * padded_[1] * padded_[0] * kLanes + c;
        for (std::size_t i = 0; i < padded_[1] * padded_[0]; ++i)
          slice[i * kLanes] = T{};
      }
    });
  });
  for (const Volume* v : volumes_)
    ranges_.push_back(fluxel::blockRanges(*v));
  computePairMax();
}

void MarchVolume::computePairMax() {
  // Floor voxels of samples run over padded 1 .. n + 1 (the border is two).
  for (int a = 0; a < 3; ++a)
    pairGrid_[a] = padded_[a] / 2;
  const std::size_t pairs = pairGrid_[0] * pairGrid_[1] * pairGrid_[2];
  try {
    pairMax_ = allocateLarge(pairs * kLanes * bytesPerVoxel(type_));
  } catch (const std::bad_alloc&) {
    throw Error(ErrorCode::TooLarge, "not enough memory for the CPU ray caster's skipping data");
  }
  visitVoxelType(type_, [&](auto tag) {
    using T = decltype(tag);
    const T* in = data<T>();
    T* out = reinterpret_cast<T*>(pairMax_.get());
    const std::size_t nx = pairGrid_[0], ny = pairGrid_[1], nz = pairGrid_[2];
    const std::size_t px = padded_[0], py = padded_[1], pz = padded_[2];
    const std::size_t rowValues = nx * kLanes, sliceValues = ny * rowValues;
    // Separably: one plane over x within each row, then over y, into
    // `slice` (pair (i, j) of the plane: voxels 2i .. 2i + 2 by 2j .. 2j + 2,
    // an index past the edge repeating the last, which changes no maximum).
    auto planeMax = [&](std::size_t z, T* rows, T* slice) {
      const T* plane = in + std::min(z, pz - 1) * strideZ();
      for (std::size_t y = 0; y < py; ++y) {
        const T* line = plane + y * strideY();
        T* row = rows + y * rowValues;
        for (std::size_t i = 0; i < nx; ++i) {
          const T* a = line + 2 * i * kLanes;
          const T* b = line + std::min(2 * i + 1, px - 1) * kLanes;
          const T* c = line + std::min(2 * i + 2, px - 1) * kLanes;
          for (std::size_t l = 0; l < kLanes; ++l)
            row[i * kLanes + l] = std::max(a[l], std::max(b[l], c[l]));
        }
      }
      for (std::size_t j = 0; j < ny; ++j) {
        const T* a = rows + 2 * j * rowValues;
        const T* b = rows + std::min(2 * j + 1, py - 1) * rowValues;
        const T* c = rows + std::min(2 * j + 2, py - 1) * rowValues;
        T* dst = slice + j * rowValues;
        for (std::size_t v = 0; v < rowValues; ++v)
          dst[v] = std::max(a[v], std::max(b[v], c[v]));
      }
    };
    // Then over z: pair k takes planes 2k .. 2k + 2, and its last plane is
    // the next pair's first, so each thread takes a run of pairs and makes
    // every plane of its run once.
    const std::size_t runs = 2 * static_cast<std::size_t>(resolveThreads(0, nz));
    parallelForBlocks(0, nz, (nz + runs - 1) / runs, 0, [&](std::size_t lo, std::size_t hi) {
      std::vector<T> rows(py * rowValues), first(sliceValues), middle(sliceValues),
          last(sliceValues);
      planeMax(2 * lo, rows.data(), first.data());
      for (std::size_t k = lo; k < hi; ++k) {
        planeMax(2 * k + 1, rows.data(), middle.data());
        planeMax(2 * k + 2, rows.data(), last.data());
        T* dst = out + k * sliceValues;
        for (std::size_t v = 0; v < sliceValues; ++v)
          dst[v] = std::max(first[v], std::max(middle[v], last[v]));
        std::swap(first, last);
      }
    });
  });
}

}  // namespace fluxel

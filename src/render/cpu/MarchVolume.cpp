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
    const std::size_t nx = pairGrid_[0], ny = pairGrid_[1], rowValues = nx * kLanes;
    // Separably: over x within each row, then over y, then over z; voxels
    // 2i .. 2i + 2 along each axis, within the padded copy.
    auto max3 = [](T* dst, const T* a, const T* b, const T* c, std::size_t n) {
      for (std::size_t v = 0; v < n; ++v)
        dst[v] = std::max(a[v], std::max(b ? b[v] : a[v], c ? c[v] : a[v]));
    };
    parallelFor(0, pairGrid_[2], 0, [&](std::size_t k) {
      std::vector<T> rows(padded_[1] * rowValues), slice(ny * rowValues), acc(ny * rowValues);
      for (std::size_t dz = 0; dz < 3 && 2 * k + dz < padded_[2]; ++dz) {
        const T* plane = in + (2 * k + dz) * strideZ();
        for (std::size_t y = 0; y < padded_[1]; ++y) {
          const T* line = plane + y * strideY();
          T* row = rows.data() + y * rowValues;
          for (std::size_t i = 0; i < nx; ++i) {
            const std::size_t x = 2 * i;
            const T* b = x + 1 < padded_[0] ? line + (x + 1) * kLanes : nullptr;
            const T* c = x + 2 < padded_[0] ? line + (x + 2) * kLanes : nullptr;
            max3(row + i * kLanes, line + x * kLanes, b, c, kLanes);
          }
        }
        for (std::size_t j = 0; j < ny; ++j) {
          const std::size_t y = 2 * j;
          const T* b = y + 1 < padded_[1] ? rows.data() + (y + 1) * rowValues : nullptr;
          const T* c = y + 2 < padded_[1] ? rows.data() + (y + 2) * rowValues : nullptr;
          max3(slice.data() + j * rowValues, rows.data() + y * rowValues, b, c, rowValues);
        }
        if (dz == 0)
          acc = slice;
        else
          max3(acc.data(), acc.data(), slice.data(), nullptr, acc.size());
      }
      std::copy(acc.begin(), acc.end(), out + k * ny * rowValues);
    });
  });
}

}  // namespace fluxel

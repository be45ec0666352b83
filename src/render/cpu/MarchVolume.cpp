#include "render/cpu/MarchVolume.h"

#include <algorithm>
#include <limits>
#include <new>
#include <string>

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
    storage_ = std::make_unique<std::byte[]>(bytes);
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
    pairMax_ = std::make_unique<std::byte[]>(pairs * kLanes * bytesPerVoxel(type_));
  } catch (const std::bad_alloc&) {
    throw Error(ErrorCode::TooLarge, "not enough memory for the CPU ray caster's skipping data");
  }
  visitVoxelType(type_, [&](auto tag) {
    using T = decltype(tag);
    const T* in = data<T>();
    T* out = reinterpret_cast<T*>(pairMax_.get());
    const std::size_t sy = strideY(), sz = strideZ();
    parallelFor(0, pairGrid_[2], 0, [&](std::size_t k) {
      for (std::size_t j = 0; j < pairGrid_[1]; ++j) {
        for (std::size_t i = 0; i < pairGrid_[0]; ++i) {
          T mx[kLanes] = {};
          for (std::size_t l = 0; l < kLanes; ++l)
            mx[l] = std::numeric_limits<T>::lowest();
          // Voxels 2i .. 2i + 2 along each axis, within the padded copy.
          const std::size_t x1 = std::min(2 * i + 3, padded_[0]);
          const std::size_t y1 = std::min(2 * j + 3, padded_[1]);
          const std::size_t z1 = std::min(2 * k + 3, padded_[2]);
          for (std::size_t z = 2 * k; z < z1; ++z) {
            for (std::size_t y = 2 * j; y < y1; ++y) {
              const T* row = in + z * sz + y * sy;
              for (std::size_t x = 2 * i; x < x1; ++x) {
                for (std::size_t l = 0; l < kLanes; ++l)
                  mx[l] = std::max(mx[l], row[x * kLanes + l]);
              }
            }
          }
          T* dst = out + ((k * pairGrid_[1] + j) * pairGrid_[0] + i) * kLanes;
          for (std::size_t l = 0; l < kLanes; ++l)
            dst[l] = mx[l];
        }
      }
    });
  });
}

}  // namespace fluxel

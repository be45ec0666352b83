#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include <glm/vec3.hpp>

#include "core/LargeBuffer.h"
#include "core/VoxelType.h"

namespace fluxel {

// Number of voxels along x, y and z.
struct Extent {
  std::size_t x = 0, y = 0, z = 0;

  std::size_t voxelCount() const { return x * y * z; }
  friend bool operator==(const Extent&, const Extent&) = default;
};

// One channel at one time point: a contiguous x-fastest voxel buffer in its
// native type, with its physical voxel size. Movable, not implicitly
// copyable: a copy of 100 MB should be asked for by name (clone()).
class Volume {
 public:
  Volume() = default;

  // Allocates without zeroing: readers overwrite every voxel, and touching the
  // memory twice would cost as much as reading the file. The caller checks the
  // size against the memory budget first (io/MemoryBudget.h).
  static Volume allocate(VoxelType type, Extent extent);
  // Allocates and sets every voxel to zero.
  static Volume zeros(VoxelType type, Extent extent);
  // Takes ownership of a buffer made by another library; `release` frees it.
  static Volume adopt(VoxelType type, Extent extent, std::byte* data, void (*release)(std::byte*));

  Volume(Volume&&) noexcept = default;
  Volume& operator=(Volume&&) noexcept = default;
  Volume(const Volume&) = delete;
  Volume& operator=(const Volume&) = delete;

  Volume clone() const;

  VoxelType type() const { return type_; }
  const Extent& extent() const { return extent_; }
  std::size_t voxelCount() const { return extent_.voxelCount(); }
  std::size_t byteSize() const { return voxelCount() * bytesPerVoxel(type_); }
  bool empty() const { return data_ == nullptr; }

  // Physical size of one voxel along x, y, z, in `unit()`.
  const glm::dvec3& spacing() const { return spacing_; }
  void setSpacing(const glm::dvec3& spacing) { spacing_ = spacing; }
  const std::string& unit() const { return unit_; }
  void setUnit(std::string unit) { unit_ = std::move(unit); }

  std::span<std::byte> bytes() { return {data_.get(), byteSize()}; }
  std::span<const std::byte> bytes() const { return {data_.get(), byteSize()}; }

  // Typed view; T must match type().
  template <typename T>
  std::span<T> voxels() {
    checkType(voxelTypeOf<T>());
    return {reinterpret_cast<T*>(data_.get()), voxelCount()};
  }
  template <typename T>
  std::span<const T> voxels() const {
    checkType(voxelTypeOf<T>());
    return {reinterpret_cast<const T*>(data_.get()), voxelCount()};
  }

  // Identity of this buffer, never reused by another allocation, and a count
  // of announced changes: caches of the voxels (GPU textures, block ranges)
  // are valid for one (id, version) pair.
  std::uint64_t id() const { return id_; }
  std::uint64_t version() const { return version_; }
  // Call after changing voxels in place so caches rebuild.
  void markModified() { ++version_; }
  // Expires when this buffer is freed, so that caches of it (GPU textures,
  // the CPU ray caster's copies) can let go at once rather than when unused
  // for a while: a time series played through frees a time point per step.
  std::weak_ptr<const void> lifetime() const { return life_; }
  // A time point of a streamed series, soon replaced by the next: caches
  // keep their copies of it only while it is drawn.
  bool shortLived() const { return shortLived_; }
  void setShortLived(bool shortLived) { shortLived_ = shortLived; }

  std::size_t index(std::size_t x, std::size_t y, std::size_t z) const {
    return (z * extent_.y + y) * extent_.x + x;
  }
  // The voxel at (x, y, z) converted to double, whatever the type.
  double valueAt(std::size_t x, std::size_t y, std::size_t z) const;

 private:
  using Buffer = LargeBuffer;
  static void releaseNew(std::byte* p) { delete[] p; }
  void checkType(VoxelType wanted) const;

  VoxelType type_ = VoxelType::UInt8;
  Extent extent_;
  glm::dvec3 spacing_{1.0, 1.0, 1.0};
  std::string unit_;
  Buffer data_{nullptr, &releaseNew};
  std::uint64_t id_ = 0;
  std::uint64_t version_ = 0;
  std::shared_ptr<const void> life_;
  bool shortLived_ = false;
};

}  // namespace fluxel

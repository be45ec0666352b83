#include "core/Volume.h"

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <new>
#include <string>

#include "core/Error.h"

namespace fluxel {

namespace {
std::uint64_t nextId() {
  static std::atomic<std::uint64_t> counter{0};
  return ++counter;
}
}  // namespace

Volume Volume::allocate(VoxelType type, Extent extent) {
  Volume v;
  v.type_ = type;
  v.extent_ = extent;
  // Not zeroed: readers and filters overwrite every voxel.
  v.data_ = allocateLarge(v.byteSize());
  v.id_ = nextId();
  v.life_ = std::make_shared<const char>('\0');
  return v;
}

Volume Volume::zeros(VoxelType type, Extent extent) {
  Volume v = allocate(type, extent);
  if (v.byteSize() > 0)
    std::memset(v.data_.get(), 0, v.byteSize());
  return v;
}

Volume Volume::adopt(VoxelType type, Extent extent, std::byte* data, void (*release)(std::byte*)) {
  Volume v;
  v.type_ = type;
  v.extent_ = extent;
  v.data_ = Buffer(data, release);
  v.id_ = nextId();
  v.life_ = std::make_shared<const char>('\0');
  return v;
}

Volume Volume::clone() const {
  Volume v = allocate(type_, extent_);
  if (byteSize() > 0)
    std::memcpy(v.data_.get(), data_.get(), byteSize());
  v.spacing_ = spacing_;
  v.unit_ = unit_;
  return v;
}

double Volume::valueAt(std::size_t x, std::size_t y, std::size_t z) const {
  const std::size_t i = index(x, y, z);
  return visitVoxelType(type_, [&](auto tag) -> double {
    using T = decltype(tag);
    return static_cast<double>(reinterpret_cast<const T*>(data_.get())[i]);
  });
}

void Volume::checkType(VoxelType wanted) const {
  if (wanted != type_) {
    throw Error(ErrorCode::InvalidArgument, "volume holds " + std::string(toString(type_)) +
                                                " voxels, not " + std::string(toString(wanted)));
  }
}

}  // namespace fluxel

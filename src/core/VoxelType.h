#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

namespace fluxel {

// The voxel types that readers produce and the renderer uploads as they are.
enum class VoxelType : std::uint8_t { UInt8, UInt16, Float32 };

constexpr std::size_t bytesPerVoxel(VoxelType type) {
  switch (type) {
    case VoxelType::UInt8:
      return 1;
    case VoxelType::UInt16:
      return 2;
    case VoxelType::Float32:
      return 4;
  }
  return 0;
}

// "uint8", "uint16", "float32".
std::string_view toString(VoxelType type);
std::optional<VoxelType> parseVoxelType(std::string_view name);

template <typename T>
constexpr VoxelType voxelTypeOf();
template <>
constexpr VoxelType voxelTypeOf<std::uint8_t>() {
  return VoxelType::UInt8;
}
template <>
constexpr VoxelType voxelTypeOf<std::uint16_t>() {
  return VoxelType::UInt16;
}
template <>
constexpr VoxelType voxelTypeOf<float>() {
  return VoxelType::Float32;
}

// Calls fn with a value of the C++ type that matches `type`, for writing one
// generic body instead of a switch in every algorithm.
template <typename Fn>
decltype(auto) visitVoxelType(VoxelType type, Fn&& fn) {
  switch (type) {
    case VoxelType::UInt8:
      return fn(std::uint8_t{});
    case VoxelType::UInt16:
      return fn(std::uint16_t{});
    case VoxelType::Float32:
      break;
  }
  return fn(float{});
}

}  // namespace fluxel

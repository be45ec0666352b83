#include "core/VoxelType.h"

namespace fluxel {

std::string_view toString(VoxelType type) {
  switch (type) {
    case VoxelType::UInt8:
      return "uint8";
    case VoxelType::UInt16:
      return "uint16";
    case VoxelType::Float32:
      return "float32";
  }
  return "unknown";
}

std::optional<VoxelType> parseVoxelType(std::string_view name) {
  if (name == "uint8")
    return VoxelType::UInt8;
  if (name == "uint16")
    return VoxelType::UInt16;
  if (name == "float32")
    return VoxelType::Float32;
  return std::nullopt;
}

}  // namespace fluxel

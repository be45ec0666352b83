#pragma once

#include <cstddef>
#include <optional>
#include <string>

#include <glm/vec3.hpp>

namespace fluxel {

struct ReadOptions {
  // Replaces the voxel size read from the file (the user knows better, or the
  // file has none). The unit replaces the file's when set.
  std::optional<glm::dvec3> spacing;
  std::optional<std::string> unit;
  // Upper bound on the bytes a reader may allocate; 0 means "what the system
  // reports as available".
  std::size_t memoryLimit = 0;
  // Threads decoding pages; 0 = one per core.
  unsigned threads = 0;
};

}  // namespace fluxel

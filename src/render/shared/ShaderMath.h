#pragma once

// The shared GLSL of RayMath.glsl compiled as C++ for the CPU reference.
#include <cstdint>

#include <glm/glm.hpp>

namespace fluxel::shader {

using namespace glm;  // NOLINT: the shared source is written in GLSL names
using uint = std::uint32_t;

#define SHARED inline
#include "render/shared/RayMath.glsl"
#undef SHARED

}  // namespace fluxel::shader

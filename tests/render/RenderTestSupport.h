#pragma once

#include <memory>

#include "render/gl/GlContext.h"
#include "render/gl/GlRenderer.h"

namespace fluxel::test {

// One headless context and GL renderer for a whole test program: making a
// context per test would dominate the run time on a software rasterizer.
GlRenderer& glRenderer();
GlContext& glContext();

}  // namespace fluxel::test

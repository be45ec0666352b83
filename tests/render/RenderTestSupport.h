#pragma once

#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "core/Dataset.h"
#include "render/FrameRequest.h"

#include "render/gl/GlContext.h"
#include "render/gl/GlRenderer.h"

namespace fluxel::test {

// One headless context and GL renderer for a whole test program: making a
// context per test would dominate the run time on a software rasterizer.
GlRenderer& glRenderer();
GlContext& glContext();

// The three renderers, for tests run with each (TEST_P), and the names
// their instantiations are listed by.
enum class Engine { Reference, Gl, CpuRayCaster };
const char* engineName(Engine engine);  // "CPU" (the reference), "GL", "CpuRayCaster"
inline std::string engineTestName(const ::testing::TestParamInfo<Engine>& info) {
  return engineName(info.param);
}

// The small three-channel sample the renderer comparisons draw: 48 × 44 ×
// 20 voxels of 0.5 × 0.5 × 2 µm, seed 5.
const Dataset& smallSample();

// A request for the small sample's channels in the comparisons' look
// (green, magenta, blue; low 0.08, alpha 0.6, range 0–200), of the given
// size and camera rotation.
FrameRequest smallSampleRequest(std::size_t width, std::size_t height, glm::vec3 rotation);

}  // namespace fluxel::test

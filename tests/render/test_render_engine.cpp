// Choosing the renderer for headless frames.
#include <gtest/gtest.h>

#include "core/Error.h"
#include "render/RenderEngine.h"
#include "render/gl/GlContext.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

TEST(RenderEngine, ParsesTheChoicesAndRefusesOthers) {
  EXPECT_EQ(parseEngineChoice("auto"), EngineChoice::Auto);
  EXPECT_EQ(parseEngineChoice("gl"), EngineChoice::Gl);
  EXPECT_EQ(parseEngineChoice("cpu"), EngineChoice::Cpu);
  EXPECT_EQ(parseEngineChoice("reference"), EngineChoice::Reference);
  EXPECT_THROW(parseEngineChoice("GL "), Error);
}

TEST(RenderEngine, KnowsSoftwareRasterizers) {
  EXPECT_TRUE(isSoftwareRasterizer("llvmpipe (LLVM 15.0.6, 256 bits)"));
  EXPECT_TRUE(isSoftwareRasterizer("softpipe"));
  EXPECT_TRUE(isSoftwareRasterizer("Mesa X11 swrast"));
  EXPECT_FALSE(isSoftwareRasterizer("NVIDIA H100 PCIe/PCIe/SSE2"));
  EXPECT_FALSE(isSoftwareRasterizer("AMD Radeon RX 7900 XTX (radeonsi, navi31, LLVM 15.0.6)"));
  EXPECT_FALSE(isSoftwareRasterizer("Mesa Intel(R) UHD Graphics 620 (KBL GT2)"));
}

TEST(RenderEngine, AutoTakesTheGpuOrTheCpuRayCaster) {
  const RenderEngine gl = makeRenderEngine(EngineChoice::Gl);
  ASSERT_TRUE(gl.context && gl.renderer);
  const bool software = isSoftwareRasterizer(gl.context->renderer());
  const RenderEngine automatic = makeRenderEngine(EngineChoice::Auto, 3);
  ASSERT_TRUE(automatic.renderer);
  EXPECT_EQ(automatic.context != nullptr, !software);
  EXPECT_EQ(automatic.description,
            software ? "cpu: 3 threads" : "gl: " + std::string(gl.context->renderer()));
  EXPECT_EQ(makeRenderEngine(EngineChoice::Cpu, 1).description, "cpu: 1 thread");
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

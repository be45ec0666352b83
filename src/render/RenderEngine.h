#pragma once

#include <memory>
#include <string>

#include "render/FrameRequest.h"

namespace fluxel {

class GlContext;

// Which renderer draws headless frames.
//   auto       the GL ray caster on a GPU; the CPU ray caster where the GL
//              driver is a software rasterizer (llvmpipe, softpipe, swrast)
//              or no context can be made: there it is the faster of the two
//   gl         the GL ray caster, on whatever driver EGL gives
//   cpu        the CPU ray caster
//   reference  the CPU reference renderer (slow; the tests' oracle)
enum class EngineChoice { Auto, Gl, Cpu, Reference };

// Parses "auto", "gl", "cpu" or "reference"; throws Error(InvalidArgument).
EngineChoice parseEngineChoice(const std::string& text);

// True for the OpenGL renderer strings of software rasterizers.
bool isSoftwareRasterizer(const std::string& glRenderer);

// A renderer with what it needs alive (a headless GL context for GL).
struct RenderEngine {
  std::unique_ptr<GlContext> context;
  std::unique_ptr<Renderer> renderer;
  std::string description;  // e.g. "gl: NVIDIA H100/PCIe", "cpu: 2 threads"

  RenderEngine();
  RenderEngine(RenderEngine&&) noexcept;
  RenderEngine& operator=(RenderEngine&&) noexcept;
  ~RenderEngine();
};

// Throws Error(Unsupported) for gl when no GL context can be made.
RenderEngine makeRenderEngine(EngineChoice choice, unsigned threads = 0);

}  // namespace fluxel

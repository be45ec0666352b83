#include "render/RenderEngine.h"

#include <algorithm>
#include <cctype>
#include <thread>

#include "core/Error.h"
#include "core/Parallel.h"
#include "render/CpuRenderer.h"
#include "render/cpu/CpuRayCaster.h"
#include "render/gl/GlContext.h"
#include "render/gl/GlRenderer.h"

namespace fluxel {

RenderEngine::RenderEngine() = default;
RenderEngine::RenderEngine(RenderEngine&&) noexcept = default;
RenderEngine& RenderEngine::operator=(RenderEngine&&) noexcept = default;
RenderEngine::~RenderEngine() {
  // GL objects go before their context, which another may have replaced as
  // the current one since.
  try {
    if (context)
      context->makeCurrent();
    renderer.reset();
  } catch (const Error&) {
    renderer.release();  // its GL objects die with the context
  }
  context.reset();
}

EngineChoice parseEngineChoice(const std::string& text) {
  if (text == "auto")
    return EngineChoice::Auto;
  if (text == "gl")
    return EngineChoice::Gl;
  if (text == "cpu")
    return EngineChoice::Cpu;
  if (text == "reference")
    return EngineChoice::Reference;
  throw Error(ErrorCode::InvalidArgument,
              "unknown renderer '" + text + "' (auto, gl, cpu or reference)");
}

bool isSoftwareRasterizer(const std::string& glRenderer) {
  std::string lower = glRenderer;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const char* name : {"llvmpipe", "softpipe", "swrast", "software rasterizer", "swr"}) {
    if (lower.find(name) != std::string::npos)
      return true;
  }
  return false;
}

RenderEngine makeRenderEngine(EngineChoice choice, unsigned threads) {
  RenderEngine e;
  const unsigned count = resolveThreads(threads, 1u << 20);
  const std::string cpuName =
      "cpu: " + std::to_string(count) + (count == 1 ? " thread" : " threads");
  if (choice == EngineChoice::Reference) {
    e.renderer = std::make_unique<CpuRenderer>(threads);
    e.description = "reference: " + cpuName.substr(5);
    return e;
  }
  if (choice == EngineChoice::Gl || choice == EngineChoice::Auto) {
    try {
      auto context = std::make_unique<GlContext>();
      const std::string name = context->renderer();
      if (choice == EngineChoice::Gl || !isSoftwareRasterizer(name)) {
        e.context = std::move(context);
        e.renderer = std::make_unique<GlRenderer>();
        e.description = "gl: " + name;
        return e;
      }
    } catch (const Error&) {
      if (choice == EngineChoice::Gl)
        throw;
    }
  }
  CpuRayCasterOptions options;
  options.threads = threads;
  e.renderer = std::make_unique<CpuRayCaster>(options);
  e.description = cpuName;
  return e;
}

}  // namespace fluxel

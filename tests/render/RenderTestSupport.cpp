#include "render/RenderTestSupport.h"

#include "process/SampleGenerator.h"

namespace fluxel::test {

GlContext& glContext() {
  static GlContext context;
  return context;
}

GlRenderer& glRenderer() {
  // Other tests make and drop contexts of their own: this one is made
  // current again for each use.
  glContext().makeCurrent();
  static GlRenderer renderer;
  return renderer;
}

const char* engineName(Engine engine) {
  switch (engine) {
    case Engine::Gl:
      return "GL";
    case Engine::CpuRayCaster:
      return "CpuRayCaster";
    case Engine::Reference:
      break;
  }
  return "CPU";
}

const Dataset& smallSample() {
  static const Dataset d = [] {
    SampleOptions o;
    o.size = {48, 44, 20};
    o.seed = 5;
    return generateSample(o);
  }();
  return d;
}

FrameRequest smallSampleRequest(std::size_t width, std::size_t height, glm::vec3 rotation) {
  FrameRequest r;
  r.width = width;
  r.height = height;
  r.view.camera.rotation = rotation;
  const glm::vec3 colours[] = {{0, 1, 0}, {1, 0, 1}, {0, 0.6f, 1}};
  for (std::size_t c = 0; c < smallSample().channelCount(); ++c) {
    ChannelSettings s;
    s.color = colours[c % 3];
    s.low = 0.08f;
    s.alpha = 0.6f;
    s.rangeMax = 200.0f;
    r.channels.push_back({&smallSample().volume(c), s});
  }
  return r;
}

}  // namespace fluxel::test

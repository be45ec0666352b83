#include "render/RenderTestSupport.h"

namespace fluxel::test {

GlContext& glContext() {
  static GlContext context;
  return context;
}

GlRenderer& glRenderer() {
  glContext();
  static GlRenderer renderer;
  return renderer;
}

}  // namespace fluxel::test

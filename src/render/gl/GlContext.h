#pragma once

#include <memory>

namespace fluxel {

// A headless OpenGL 4.5 core context through EGL, needing no X server: the
// Mesa surfaceless platform first, the EGL device platform as fallback.
class GlContext {
 public:
  // Throws Error(Unsupported) with EGL's reason when no context can be made.
  GlContext();
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  void makeCurrent();
  const char* renderer() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fluxel

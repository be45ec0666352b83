#include "render/gl/GlProgram.h"

#include <string>

#include <glm/gtc/type_ptr.hpp>

#include "core/Error.h"

namespace fluxel {

namespace shaders {
extern const char* const RayMath_glsl;
}

GlProgram::GlProgram(const char* body, const std::string& defines) {
  const char* sources[] = {"#version 450 core\n#define SHARED\n", defines.c_str(),
                           shaders::RayMath_glsl, "\n", body};
  const GLuint shader = glCreateShader(GL_COMPUTE_SHADER);
  glShaderSource(shader, 5, sources, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[4096];
    glGetShaderInfoLog(shader, sizeof log, nullptr, log);
    glDeleteShader(shader);
    throw Error(ErrorCode::Unsupported, std::string("compute shader does not compile: ") + log);
  }
  id_ = glCreateProgram();
  glAttachShader(id_, shader);
  glLinkProgram(id_);
  glDeleteShader(shader);
  glGetProgramiv(id_, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[4096];
    glGetProgramInfoLog(id_, sizeof log, nullptr, log);
    throw Error(ErrorCode::Unsupported, std::string("compute shader does not link: ") + log);
  }
}

GlProgram::~GlProgram() {
  glDeleteProgram(id_);
}

GLint GlProgram::location(const std::string& name) {
  auto it = locations_.find(name);
  if (it == locations_.end())
    it = locations_.emplace(name, glGetUniformLocation(id_, name.c_str())).first;
  return it->second;
}

void GlProgram::set(const std::string& name, const glm::mat4& m) {
  glProgramUniformMatrix4fv(id_, location(name), 1, GL_FALSE, glm::value_ptr(m));
}

void GlProgram::set(const std::string& name, const shader::ChannelTf& tf) {
  set(name + ".color", tf.color);
  set(name + ".alpha", tf.alpha);
  set(name + ".gammaInv", tf.gammaInv);
  set(name + ".offset", tf.offset);
  set(name + ".low", tf.low);
  set(name + ".high", tf.high);
  set(name + ".boundary", tf.boundary);
  set(name + ".ambient", tf.ambient);
  set(name + ".diffuse", tf.diffuse);
  set(name + ".specular", tf.specular);
  set(name + ".shininess", tf.shininess);
  set(name + ".shading", tf.shading);
}

}  // namespace fluxel

#include <cstdio>
#include <memory>
#include <string>

#include "cli/Commands.h"
#include "cli/RenderSetup.h"
#include "core/Error.h"
#include "io/PngFile.h"
#include "render/CpuRenderer.h"
#include "render/gl/GlContext.h"
#include "render/gl/GlRenderer.h"

namespace fluxel::cli {

namespace {

struct RenderCliOptions {
  SceneOptions scene;
  std::string output;
  std::string renderer = "gl";
};

void run(const RenderCliOptions& o) {
  const Scene scene = buildScene(o.scene);
  const FrameRequest request = frameRequest(scene, o.scene.width, o.scene.height);
  Image image;
  if (o.renderer == "cpu") {
    image = CpuRenderer().render(request);
  } else {
    GlContext context;
    GlRenderer renderer;
    image = renderer.render(request);
  }
  writePng(image, o.output);
  std::printf("wrote %s (%zu × %zu)\n", o.output.c_str(), image.width, image.height);
}

}  // namespace

void addRenderCommand(CLI::App& app) {
  auto options = std::make_shared<RenderCliOptions>();
  CLI::App* cmd =
      app.add_subcommand("render", "Render volumes to a PNG, headless (no display needed)");
  addSceneOptions(*cmd, options->scene);
  cmd->add_option("-o,--output", options->output, "Output PNG")->required();
  cmd->add_option("--renderer", options->renderer,
                  "gl: the OpenGL ray caster; cpu: the reference renderer (slow)")
      ->check(CLI::IsMember({"gl", "cpu"}))
      ->capture_default_str();
  cmd->callback([options] { run(*options); });
}

}  // namespace fluxel::cli

#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "cli/Commands.h"
#include "cli/Progress.h"
#include "cli/RenderSetup.h"
#include "core/Error.h"
#include "io/MemoryBudget.h"
#include "io/PngFile.h"
#include "io/ProjectFile.h"
#include "render/RenderEngine.h"
#include "scene/ViewDetail.h"

namespace fluxel::cli {

namespace {

struct RenderCliOptions {
  SceneOptions scene;
  std::string output;
  std::string renderer = "auto";
  std::optional<std::size_t> viewIndex;
  std::string saveProject;
};

Image draw(Renderer& renderer, const ProjectScene& scene, const RenderCliOptions& o) {
  const std::size_t views = scene.project.views.size();
  if (o.viewIndex && *o.viewIndex >= views) {
    throw Error(ErrorCode::InvalidArgument,
                "the project has " + std::to_string(views) + (views == 1 ? " view" : " views") +
                    "; there is no view " + std::to_string(*o.viewIndex) +
                    " (--view-index counts from 0: 0 is View 1)");
  }
  if (o.viewIndex)
    return renderView(renderer, scene, *o.viewIndex, o.scene.width, o.scene.height);
  return renderLayout(renderer, scene, o.scene.width, o.scene.height);
}

void runRender(const RenderCliOptions& o) {
  ProjectScene scene = buildScene(o.scene);
  {
    // A pyramid seen zoomed in: the part in view at the level its pixels need.
    TerminalProgress bar("reading the detail in view");
    const std::size_t limit = defaultMemoryLimit() ? defaultMemoryLimit() : availableMemory();
    for (const std::string& note :
         readViewDetail(scene, o.scene.width, o.scene.height, limit, bar.callback()))
      std::fprintf(stderr, "%s\n", note.c_str());
  }
  if (!o.saveProject.empty()) {
    writeProject(scene.project, o.saveProject);
    std::printf("wrote %s\n", o.saveProject.c_str());
  }
  RenderEngine engine = makeRenderEngine(parseEngineChoice(o.renderer));
  const Image image = draw(*engine.renderer, scene, o);
  writePng(image, o.output);
  std::printf("wrote %s (%zu × %zu)\n", o.output.c_str(), image.width, image.height);
}

}  // namespace

void addRenderCommand(CLI::App& app) {
  auto options = std::make_shared<RenderCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "render", "Render volumes or a project to a PNG, headless (no display needed)");
  addSceneOptions(*cmd, options->scene);
  cmd->add_option("-o,--output", options->output, "Output PNG")->required();
  addRendererOption(*cmd, options->renderer);
  cmd->add_option(
      "--view-index", options->viewIndex,
      "Render one view of a project, counted from 0 (0 is View 1 of the viewer); without "
      "it, the whole layout");
  cmd->add_option("--save-project", options->saveProject,
                  "Also save the project behind the picture (.fluxel)");
  cmd->callback([options] { runRender(*options); });
}

}  // namespace fluxel::cli

#include <cstdio>
#include <filesystem>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/Commands.h"
#include "cli/RenderSetup.h"
#include "core/Error.h"
#include "io/AtomicFile.h"
#include "io/PngFile.h"
#include "io/ProjectFile.h"
#include "render/RenderEngine.h"

namespace fluxel::cli {

namespace fs = std::filesystem;

namespace {

struct ApplyOptions {
  std::string project;
  std::vector<std::string> to;
  std::string outDir;
  std::size_t dataset = 0;
  std::string levels = "project";
  std::size_t width = 512, height = 512;
  std::string renderer = "auto";
  bool noUserDefaults = false;
};

// The project's settings on other data: the same views, channel looks,
// meshes, regions and culling, with dataset `index` read from `path`.
// Display ranges follow the voxel type when it differs (8 against 16 bit),
// or the new data's own auto levels with --levels auto; channels the
// project does not describe start fresh.
ProjectScene sceneFor(const Project& project, const SceneDataset& original, std::size_t index,
                      const std::string& path, const ApplyOptions& o,
                      const UserDefaults& defaults) {
  Project p = project;
  ProjectDataset& ds = p.datasets.at(index);
  DataSource source;
  source.paths = {fs::absolute(path).lexically_normal().string()};
  Dataset data = openSource(source);
  const std::vector<ChannelSettings> fresh = startingChannelSettings(data, defaults);
  const VoxelType from = original.data ? original.data->type() : data.type();
  const PresetRange range = o.levels == "auto"    ? PresetRange::KeepTarget
                            : from != data.type() ? PresetRange::ScaleToType
                                                  : PresetRange::Keep;
  std::vector<ChannelSettings> channels = fresh;
  for (std::size_t c = 0; c < channels.size() && c < ds.channels.size(); ++c) {
    const ChannelPreset look{"", capture(ds.channels[c]), from};
    applyPreset(look, channels[c], data.type(), range);
  }
  ds.name = fs::path(path).filename().string();
  ds.source = source;
  ds.frame = 0;
  ds.channels = channels;
  ds.channelUnknown.clear();
  ProjectScene scene;
  scene.project = std::move(p);
  scene.datasets.resize(scene.project.datasets.size());
  for (std::size_t d = 0; d < scene.datasets.size(); ++d) {
    if (d != index)
      loadDataset(scene, d, defaults);
  }
  scene.datasets[index] = SceneDataset{std::move(data), {}};
  // The meshes, and with them the regions and culling made from them, carry
  // over: the new sample is seen through the same regions.
  scene.meshes.resize(scene.project.meshes.size());
  for (std::size_t m = 0; m < scene.meshes.size(); ++m)
    loadMesh(scene, m);
  return scene;
}

std::string uniqueStem(const std::string& path, std::set<std::string>& used) {
  std::string stem = fs::path(path).stem().string();
  if (stem.empty())
    stem = fs::path(path).parent_path().filename().string();
  if (stem.empty() || stem == "sheet" || stem == "project")
    stem = "sample";
  std::string name = stem;
  for (int i = 2; used.count(name); ++i)
    name = stem + "-" + std::to_string(i);
  used.insert(name);
  return name;
}

void run(const ApplyOptions& o) {
  if (!isProjectFile(o.project))
    throw Error(ErrorCode::InvalidArgument, o.project, "expected a project file (.fluxel)");
  SceneOptions sceneOptions;
  sceneOptions.noUserDefaults = o.noUserDefaults;
  const UserDefaults defaults = userDefaults(sceneOptions);
  const OpenedProject opened = readProject(o.project);
  if (o.dataset >= opened.project.datasets.size()) {
    throw Error(ErrorCode::InvalidArgument, o.project,
                "the project has no dataset " + std::to_string(o.dataset));
  }
  const ProjectScene reference = loadScene(opened.project, defaults);
  std::error_code ec;
  fs::create_directories(o.outDir, ec);
  if (ec)
    throw Error(ErrorCode::WriteFailed, o.outDir, "cannot create the folder: " + ec.message());

  RenderEngine engine = makeRenderEngine(parseEngineChoice(o.renderer));
  Renderer* renderer = engine.renderer.get();

  std::vector<Image> images;
  nlohmann::json listing = nlohmann::json::array();
  std::set<std::string> used;
  const glm::vec3 background = opened.project.views.empty()
                                   ? glm::vec3(0.0f)
                                   : opened.project.views.front().settings.background;
  // The project's own sample first, when its data are there: the reference
  // the others are compared with.
  if (reference.datasets[o.dataset].data) {
    Image image = renderLayout(*renderer, reference, o.width, o.height);
    const fs::path file = fs::path(o.outDir) / "project.png";
    writePng(image, file);
    used.insert("project");
    listing.push_back({{"image", "project.png"},
                       {"data", opened.project.datasets[o.dataset].source.paths.front()}});
    images.push_back(std::move(image));
  } else {
    std::fprintf(stderr, "%s: its own data are missing (%s); only the other samples are drawn\n",
                 o.project.c_str(), reference.datasets[o.dataset].problem.c_str());
  }
  for (const std::string& path : o.to) {
    const ProjectScene scene =
        sceneFor(opened.project, reference.datasets[o.dataset], o.dataset, path, o, defaults);
    Image image = renderLayout(*renderer, scene, o.width, o.height);
    const std::string name = uniqueStem(path, used) + ".png";
    writePng(image, fs::path(o.outDir) / name);
    std::printf("wrote %s\n", (fs::path(o.outDir) / name).c_str());
    listing.push_back({{"image", name}, {"data", fs::absolute(path).lexically_normal().string()}});
    images.push_back(std::move(image));
  }
  const Image sheet = contactSheet(images, o.height, 8, background);
  writePng(sheet, fs::path(o.outDir) / "sheet.png");
  writeTextFileAtomically(fs::path(o.outDir) / "sheet.json",
                          nlohmann::json{{"left_to_right", listing}}.dump(2) + "\n");
  std::printf("wrote %s (%zu × %zu, %zu samples)\n", (fs::path(o.outDir) / "sheet.png").c_str(),
              sheet.width, sheet.height, images.size());
}

}  // namespace

void addApplyCommand(CLI::App& app) {
  auto o = std::make_shared<ApplyOptions>();
  CLI::App* cmd = app.add_subcommand(
      "apply",
      "Render other samples with a project's settings and views, plus a side-by-side "
      "sheet for comparing them");
  cmd->add_option("project", o->project, "The project (.fluxel)")->required();
  cmd->add_option("--to", o->to, "Data files, plane folders or patterns: one sample each")
      ->required();
  cmd->add_option("-o,--output", o->outDir, "Output folder")->required();
  cmd->add_option("--dataset", o->dataset, "Which dataset of the project the samples replace")
      ->capture_default_str();
  cmd->add_option("--levels", o->levels,
                  "project: the project's display ranges (scaled when the voxel type differs), "
                  "so brightness compares; auto: each sample's own auto levels")
      ->check(CLI::IsMember({"project", "auto"}))
      ->capture_default_str();
  cmd->add_option("--width", o->width, "Image width per sample")
      ->check(CLI::Range(1, 8192))
      ->capture_default_str();
  cmd->add_option("--height", o->height, "Image height per sample")
      ->check(CLI::Range(1, 8192))
      ->capture_default_str();
  addRendererOption(*cmd, o->renderer);
  cmd->add_flag("--no-user-defaults", o->noUserDefaults,
                "Ignore the settings saved with `fluxel defaults`");
  cmd->callback([o] { run(*o); });
}

}  // namespace fluxel::cli

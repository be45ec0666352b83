#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/Commands.h"
#include "cli/Progress.h"
#include "cli/RenderSetup.h"
#include "core/Error.h"
#include "io/AtomicFile.h"
#include "io/MovieFile.h"
#include "io/PngFile.h"
#include "io/ProjectFile.h"
#include "io/VideoEncoder.h"
#include "render/RenderEngine.h"
#include "scene/Movie.h"
#include "scene/MovieRender.h"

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
  std::string movie;     // a movie spec made for every sample, and side by side
  bool salvage = false;  // open what is readable of truncated samples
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
  // The same image of each sample's file: its acquisitions share a layout.
  source.series = ds.source.series;
  source.level = ds.source.level;
  source.salvage = o.salvage;
  Dataset data = openSource(source);
  // What a reader left out of a salvaged sample is said.
  for (const std::string& note : data.notes())
    std::fprintf(stderr, "%s: %s\n", path.c_str(), note.c_str());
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

// The movie of every sample (STEM.mp4) and all of them side by side in the
// sheet's order (sheet.mp4), drawn frame by frame in one pass: each frame of
// each sample is drawn once, for its movie and the sheet's.
void makeMovies(Renderer& renderer, MovieSpec spec, const std::vector<ProjectScene*>& scenes,
                const std::vector<std::string>& stems, const ApplyOptions& o,
                glm::vec3 background) {
  spec.width = o.width;
  spec.height = o.height;
  for (const ProjectScene* scene : scenes)
    checkMovieTargets(spec, scene->project);
  const std::size_t frames = movieFrameCount(spec);
  struct Output {
    fs::path target, temp;
    std::unique_ptr<VideoEncoder> encoder;
  };
  std::vector<Output> outputs;
  auto open = [&](const std::string& name, std::size_t w, std::size_t h) {
    Output out;
    out.target = fs::path(o.outDir) / name;
    out.temp = out.target.string() + ".tmp-" + std::to_string(static_cast<long>(::getpid()));
    out.encoder =
        std::make_unique<VideoEncoder>(out.temp, movieVideoSettings(spec, w, h, background));
    outputs.push_back(std::move(out));
  };
  try {
    for (const std::string& stem : stems)
      open(stem + ".mp4", o.width, o.height);
    TerminalProgress bar("movies");
    for (std::size_t k = 0; k < frames; ++k) {
      std::vector<Image> row;
      for (std::size_t i = 0; i < scenes.size(); ++i) {
        row.push_back(renderMovieFrame(renderer, *scenes[i], spec, k, o.width, o.height));
        outputs[i].encoder->add(row.back());
      }
      const Image sheet = contactSheet(row, o.height, 8, background);
      if (outputs.size() == scenes.size())
        open("sheet.mp4", sheet.width, sheet.height);
      outputs.back().encoder->add(sheet);
      bar.update(static_cast<double>(k + 1) / static_cast<double>(frames));
    }
    for (Output& out : outputs) {
      out.encoder->finish();
      out.encoder.reset();
      fs::rename(out.temp, out.target);
      std::printf("wrote %s\n", out.target.c_str());
    }
  } catch (...) {
    for (Output& out : outputs) {
      out.encoder.reset();
      std::error_code ec;
      fs::remove(out.temp, ec);
    }
    throw;
  }
}

void runApply(const ApplyOptions& o) {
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
  ProjectScene reference = loadScene(opened.project, defaults);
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
  // With a movie, every sample's scene stays loaded: the side-by-side
  // movie draws them all, frame by frame.
  std::vector<ProjectScene> kept;
  std::vector<std::string> stems;
  if (reference.datasets[o.dataset].data)
    stems.push_back("project");
  for (const std::string& path : o.to) {
    ProjectScene scene =
        sceneFor(opened.project, reference.datasets[o.dataset], o.dataset, path, o, defaults);
    Image image = renderLayout(*renderer, scene, o.width, o.height);
    const std::string stem = uniqueStem(path, used);
    const std::string name = stem + ".png";
    writePng(image, fs::path(o.outDir) / name);
    std::printf("wrote %s\n", (fs::path(o.outDir) / name).c_str());
    listing.push_back({{"image", name}, {"data", fs::absolute(path).lexically_normal().string()}});
    images.push_back(std::move(image));
    stems.push_back(stem);
    if (!o.movie.empty())
      kept.push_back(std::move(scene));
  }
  const Image sheet = contactSheet(images, o.height, 8, background);
  writePng(sheet, fs::path(o.outDir) / "sheet.png");
  writeTextFileAtomically(fs::path(o.outDir) / "sheet.json",
                          nlohmann::json{{"left_to_right", listing}}.dump(2) + "\n");
  std::printf("wrote %s (%zu × %zu, %zu samples)\n", (fs::path(o.outDir) / "sheet.png").c_str(),
              sheet.width, sheet.height, images.size());
  if (o.movie.empty())
    return;
  std::vector<ProjectScene*> scenes;
  if (reference.datasets[o.dataset].data)
    scenes.push_back(&reference);
  for (ProjectScene& scene : kept)
    scenes.push_back(&scene);
  makeMovies(*renderer, readMovieFile(o.movie), scenes, stems, o, background);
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
  cmd->add_flag("--salvage", o->salvage,
                "Open what is readable of a truncated sample, saying what was dropped, "
                "rather than stopping");
  cmd->add_option("--movie", o->movie,
                  "A movie spec (docs/movies.md): also make it of every sample (NAME.mp4) and of "
                  "all of them side by side (sheet.mp4), at --width × --height each");
  cmd->callback([o] { runApply(*o); });
}

}  // namespace fluxel::cli

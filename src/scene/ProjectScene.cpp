#include "scene/ProjectScene.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include <glm/gtc/matrix_transform.hpp>

#include "core/Error.h"
#include "io/MeshReader.h"
#include "io/ReaderRegistry.h"
#include "process/Resample.h"
#include "render/DefaultSettings.h"
#include "scene/FinestSample.h"

namespace fluxel {

Dataset openSource(const DataSource& source, ReadOptions read, std::size_t frame) {
  if (source.paths.empty())
    throw Error(ErrorCode::InvalidArgument, "a dataset names no files");
  read.spacing = source.spacing;
  read.unit = source.unit;
  read.series = source.series;
  if (source.level)
    read.level = source.level;  // else the level `read` asks for, if any
  read.salvage = source.salvage;
  read.streamFrames = true;
  if (!source.filesAreChannels && source.paths.size() > 1) {
    throw Error(ErrorCode::InvalidArgument, source.paths[1],
                "several files in one dataset must be its channels (files_are_channels)");
  }
  std::vector<std::filesystem::path> paths(source.paths.begin(), source.paths.end());
  Dataset data = openChannels(paths, read);
  if (frame >= data.frameCount()) {
    throw Error(ErrorCode::Inconsistent, source.paths.front(),
                "the project shows time point " + std::to_string(frame) + " of " +
                    std::to_string(data.frameCount()));
  }
  data.showFrame(frame, frame + 1);
  return data;
}

std::vector<ChannelSettings> startingChannelSettings(const Dataset& data,
                                                     const UserDefaults& defaults,
                                                     std::size_t frame) {
  // A pyramid opened at a coarser level starts with the looks of its finest
  // (the auto levels and opacities measured on a sample of its voxels),
  // metered as the level is drawn.
  const std::optional<Dataset> finest = finestSample(data, frame);
  const std::vector<AutoLevels> fine = finest ? seriesLevels(*finest) : std::vector<AutoLevels>{};
  std::vector<ChannelSettings> channels =
      finest ? allChannelDefaults(*finest, fine) : allChannelDefaults(data, frame);
  for (ChannelSettings& s : channels)
    apply(defaults.channel, s);
  // Metered with the user's look in place; a saved luminance is the user's.
  bool userLuminance = false;
  for (const auto& kv : defaults.channel.values)
    userLuminance = userLuminance || kv.first == "luminance";
  if (!userLuminance && finest) {
    // The level's means dim the brightest structures: it is metered with its
    // display range narrowed as far, so that its light is the finest's.
    std::vector<ChannelSettings> metered = channels;
    const std::vector<AutoLevels> coarse = seriesLevels(data, frame);
    for (std::size_t c = 0; c < metered.size(); ++c) {
      ChannelSettings& m = metered[c];
      const double reach = fine[c].high - fine[c].background;
      if (reach > 0.0) {
        const double dimmed =
            std::clamp((coarse[c].high - coarse[c].background) / reach, 0.05, 1.0);
        m.rangeMax = m.rangeMin + static_cast<float>(dimmed) * (m.rangeMax - m.rangeMin);
      }
    }
    exposeChannels(data, metered, frame);
    for (std::size_t c = 0; c < channels.size(); ++c)
      channels[c].luminance = metered[c].luminance;
  } else if (!userLuminance) {
    exposeChannels(data, channels, frame);
  }
  return channels;
}

void loadDataset(ProjectScene& scene, std::size_t index, const UserDefaults& defaults,
                 std::function<bool(double)> progress) {
  ProjectDataset& ds = scene.project.datasets[index];
  SceneDataset& loaded = scene.datasets[index];
  try {
    ReadOptions read;
    read.progress = std::move(progress);
    Dataset data = openSource(ds.source, read, ds.frame);
    // More channels than the project knows: the new ones start fresh.
    if (ds.channels.size() < data.channelCount()) {
      const auto fresh = startingChannelSettings(data, defaults, ds.frame);
      for (std::size_t c = ds.channels.size(); c < data.channelCount(); ++c)
        ds.channels.push_back(fresh[c]);
    }
    if (ds.name.empty())
      ds.name = std::filesystem::path(ds.source.paths.front()).filename().string();
    loaded.data = std::move(data);
    loaded.problem.clear();
  } catch (const Error& e) {
    if (e.code() == ErrorCode::Cancelled)
      throw;
    loaded.data.reset();
    loaded.problem = e.what();
  }
}

TriangleMesh openMeshSource(const MeshSource& source, std::function<bool(double)> progress) {
  if (source.shape) {
    if (!(source.size.x > 0 && source.size.y > 0 && source.size.z > 0))
      throw Error(ErrorCode::InvalidArgument, "a shape's size must be positive");
    return makeShape(*source.shape, source.size);
  }
  MeshReadOptions options;
  options.progress = std::move(progress);
  MeshFile file = readMeshFile(source.path, options);
  for (MeshPart& part : file.parts) {
    if (source.part.empty() || part.name == source.part)
      return std::move(part.mesh);
  }
  std::string names;
  for (const MeshPart& part : file.parts)
    names += (names.empty() ? "" : ", ") + part.name;
  throw Error(ErrorCode::NotFound, source.path,
              "has no part named '" + source.part + "' (it has " + names + ")");
}

void loadMesh(ProjectScene& scene, std::size_t index, std::function<bool(double)> progress) {
  SceneMesh& loaded = scene.meshes.at(index);
  try {
    auto mesh = std::make_shared<TriangleMesh>(
        openMeshSource(scene.project.meshes[index].source, std::move(progress)));
    loaded.bounds = meshBounds(*mesh);
    loaded.mesh = std::move(mesh);
    loaded.problem.clear();
  } catch (const Error& e) {
    if (e.code() == ErrorCode::Cancelled)
      throw;
    loaded.mesh.reset();
    loaded.problem = e.what();
  }
}

namespace {

// Colours for meshes a file does not colour, in turn.
glm::vec3 meshColor(std::size_t index) {
  static const glm::vec3 colors[] = {{0.9f, 0.75f, 0.3f},  {0.35f, 0.8f, 0.95f},
                                     {0.95f, 0.45f, 0.6f}, {0.55f, 0.9f, 0.4f},
                                     {0.75f, 0.6f, 1.0f},  {1.0f, 0.6f, 0.3f}};
  return colors[index % std::size(colors)];
}

}  // namespace

PreparedMeshes prepareMeshFile(const std::string& path, std::function<bool(double)> progress) {
  const std::string absolute = std::filesystem::absolute(path).lexically_normal().string();
  MeshReadOptions options;
  options.progress = std::move(progress);
  MeshFile file = readMeshFile(absolute, options);
  PreparedMeshes out;
  out.notes = file.notes;
  const std::string stem = std::filesystem::path(absolute).stem().string();
  for (std::size_t i = 0; i < file.parts.size(); ++i) {
    MeshPart& part = file.parts[i];
    ProjectMesh m;
    m.name = file.parts.size() == 1 ? stem : stem + " · " + part.name;
    m.source.path = absolute;
    m.source.part = file.parts.size() == 1 ? std::string() : part.name;
    m.settings.color = part.color.value_or(meshColor(i));
    auto mesh = std::make_shared<TriangleMesh>(std::move(part.mesh));
    SceneMesh loaded{nullptr, meshBounds(*mesh), {}};
    loaded.mesh = std::move(mesh);
    out.meshes.push_back(std::move(m));
    out.loaded.push_back(std::move(loaded));
  }
  return out;
}

PreparedMeshes prepareShape(ShapeKind kind, glm::vec3 size, glm::vec3 centre) {
  PreparedMeshes out;
  ProjectMesh m;
  m.name = shapeNames()[static_cast<std::size_t>(kind)];
  m.source.shape = kind;
  m.source.size = size;
  m.settings.translate = centre;  // shapes are made about the origin
  m.settings.opacity = 0.5f;
  auto mesh = std::make_shared<TriangleMesh>(makeShape(kind, size));
  SceneMesh loaded{nullptr, meshBounds(*mesh), {}};
  loaded.mesh = std::move(mesh);
  out.meshes.push_back(std::move(m));
  out.loaded.push_back(std::move(loaded));
  return out;
}

std::size_t addPreparedMeshes(ProjectScene& scene, PreparedMeshes prepared,
                              const std::vector<std::size_t>& views) {
  const std::size_t first = scene.project.meshes.size();
  for (std::size_t i = 0; i < prepared.meshes.size(); ++i) {
    ProjectMesh& m = prepared.meshes[i];
    scene.project.meshes.push_back(std::move(m));
    scene.meshes.push_back(std::move(prepared.loaded[i]));
    const std::size_t index = scene.project.meshes.size() - 1;
    for (std::size_t v = 0; v < scene.project.views.size(); ++v) {
      if (views.empty() || std::find(views.begin(), views.end(), v) != views.end())
        scene.project.views[v].meshes.push_back(index);
    }
  }
  return first;
}

ProjectScene loadScene(Project project, const UserDefaults& defaults,
                       const std::function<bool(double)>& progress) {
  ProjectScene scene;
  scene.project = std::move(project);
  scene.datasets.resize(scene.project.datasets.size());
  scene.meshes.resize(scene.project.meshes.size());
  const std::size_t count = scene.datasets.size() + scene.meshes.size();
  const double n = static_cast<double>(count);
  for (std::size_t i = 0; i < count; ++i) {
    std::function<bool(double)> part;
    if (progress) {
      if (!progress(static_cast<double>(i) / n))
        throw Error(ErrorCode::Cancelled, "loading the project was cancelled");
      part = [&progress, i, n](double f) { return progress((static_cast<double>(i) + f) / n); };
    }
    if (i < scene.datasets.size())
      loadDataset(scene, i, defaults, part);
    else
      loadMesh(scene, i - scene.datasets.size(), part);
  }
  return scene;
}

PreparedDataset prepareDataset(DataSource source, const UserDefaults& defaults,
                               std::function<bool(double)> progress) {
  for (std::string& p : source.paths) {
    p = std::filesystem::absolute(p).lexically_normal().string();
    while (p.size() > 1 && p.back() == '/')
      p.pop_back();  // a folder picked as "planes/": named by its own name
  }
  ReadOptions read;
  read.progress = std::move(progress);
  PreparedDataset prepared{source, openSource(source, read), {}};
  prepared.channels = startingChannelSettings(prepared.data, defaults);
  return prepared;
}

std::size_t addPrepared(ProjectScene& scene, PreparedDataset prepared,
                        const UserDefaults& defaults) {
  ProjectDataset ds;
  ds.name = std::filesystem::path(prepared.source.paths.front()).filename().string();
  // An image of a file holding several is named by the file and the image.
  if (!prepared.data.series().empty())
    ds.name += " [" + prepared.data.series() + "]";
  ds.source = std::move(prepared.source);
  ds.channels = std::move(prepared.channels);
  scene.project.datasets.push_back(std::move(ds));
  scene.datasets.push_back(SceneDataset{std::move(prepared.data), {}});
  const std::size_t index = scene.project.datasets.size() - 1;
  if (scene.project.views.empty()) {
    ProjectView view;
    // Framed on what the data show, unless the user's defaults say otherwise.
    apply(defaults.view, view.settings);
    view.datasets = {index};
    scene.project.views.push_back(view);
    scene.project.views.back().settings.camera = startingCamera(scene, 0, defaults);
  }
  return index;
}

std::size_t addDataset(ProjectScene& scene, DataSource source, const UserDefaults& defaults) {
  return addPrepared(scene, prepareDataset(std::move(source), defaults), defaults);
}

std::vector<double> PlacedVolumes::key(const Volume& source, const glm::dmat4& worldToVoxel,
                                       const WorldGrid& grid) {
  std::vector<double> key = {static_cast<double>(source.id()),
                             static_cast<double>(source.version()),
                             grid.origin.x,
                             grid.origin.y,
                             grid.origin.z,
                             grid.spacing.x,
                             grid.spacing.y,
                             grid.spacing.z,
                             static_cast<double>(grid.extent.x),
                             static_cast<double>(grid.extent.y),
                             static_cast<double>(grid.extent.z)};
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r)
      key.push_back(worldToVoxel[c][r]);
  }
  return key;
}

const Volume& PlacedVolumes::get(const Volume& source, const glm::dmat4& worldToVoxel,
                                 const WorldGrid& grid) {
  Entry& e = entries_[key(source, worldToVoxel, grid)];
  if (!e.volume) {
    e.volume = std::make_unique<Volume>(resample(source, worldToVoxel, grid));
    e.source = source.lifetime();
  }
  e.lastRequest = request_;
  e.lastUse = std::chrono::steady_clock::now();
  return *e.volume;
}

void PlacedVolumes::put(const std::vector<double>& key, std::unique_ptr<Volume> volume,
                        std::weak_ptr<const void> source) {
  Entry& e = entries_[key];
  e.volume = std::move(volume);
  e.source = std::move(source);
  e.lastRequest = request_;
  e.lastUse = std::chrono::steady_clock::now();
}

void PlacedVolumes::endRequest() {
  ++request_;
  const auto now = std::chrono::steady_clock::now();
  for (auto it = entries_.begin(); it != entries_.end();) {
    const bool old =
        it->second.source.expired() || (request_ - it->second.lastRequest > 16 &&
                                        now - it->second.lastUse > std::chrono::seconds(30));
    it = old ? entries_.erase(it) : std::next(it);
  }
}

namespace {

// The view's datasets that have data, and each one's spacing in the unit of
// the first (known units of length converted; others taken as they are).
struct ShownDataset {
  std::size_t index;
  const Dataset* data;
  glm::dvec3 spacing;
  Placement placement;  // of its voxels: a box of a level where the whole has it
};

Placement placementOf(const Placement& placement, const Dataset& data, const glm::dvec3& spacing) {
  const auto& box = data.levelBox();
  return box ? boxPlacement(placement, box->whole, box->origin, data.extent(), spacing) : placement;
}

std::vector<ShownDataset> shownDatasets(const ProjectScene& scene, std::size_t view) {
  std::vector<ShownDataset> shown;
  double worldUnit = 0.0;
  for (std::size_t d : scene.project.views.at(view).datasets) {
    const SceneDataset& loaded = scene.datasets.at(d);
    if (!loaded.data)
      continue;
    const double unit = micrometresPer(loaded.data->unit());
    if (shown.empty())
      worldUnit = unit;
    const double scale = unit > 0.0 && worldUnit > 0.0 ? unit / worldUnit : 1.0;
    const glm::dvec3 spacing = loaded.data->spacing() * scale;
    shown.push_back({d, &*loaded.data, spacing,
                     placementOf(scene.project.datasets[d].placement, *loaded.data, spacing)});
  }
  return shown;
}

}  // namespace

bool viewNeedsPlacing(const ProjectScene& scene, std::size_t view) {
  const std::vector<ShownDataset> shown = shownDatasets(scene, view);
  for (const ShownDataset& d : shown) {
    const Placement& p = d.placement;
    if (p.rotation != glm::dvec3(0.0))
      return true;
    const ShownDataset& first = shown.front();
    // The same voxels in the world, but written in other units, still need
    // one grid: the renderers take channels of one spacing as they are.
    if (d.data->extent() != first.data->extent() || d.spacing != first.spacing ||
        d.data->spacing() != first.data->spacing() || p.offset != first.placement.offset)
      return true;
  }
  return false;
}

WorldGrid viewGrid(const ProjectScene& scene, std::size_t view) {
  std::vector<PlacedExtent> placed;
  double voxels = 0.0;
  for (const ShownDataset& d : shownDatasets(scene, view)) {
    placed.push_back({d.data->extent(), d.spacing, d.placement});
    const Extent e = d.data->extent();
    voxels += static_cast<double>(e.x) * static_cast<double>(e.y) * static_cast<double>(e.z);
  }
  // Room for twice the voxels shown (a finer dataset over a larger one),
  // and never less than 16 M voxels.
  const auto budget = static_cast<std::size_t>(std::max(2.0 * voxels, 16777216.0));
  return unionGrid(placed, budget);
}

namespace {

// A dataset's map from world to voxel coordinates as the view places it.
glm::dmat4 worldToVoxelOf(const std::vector<ShownDataset>& shown, std::size_t dataset) {
  const auto at = std::find_if(shown.begin(), shown.end(),
                               [dataset](const ShownDataset& s) { return s.index == dataset; });
  return glm::inverse(voxelToWorld(at->data->extent(), at->spacing, at->placement));
}

}  // namespace

VoxelGrid datasetGrid(const ProjectScene& scene, std::size_t view, std::size_t dataset) {
  const std::vector<ShownDataset> shown = shownDatasets(scene, view);
  const auto at = std::find_if(shown.begin(), shown.end(),
                               [dataset](const ShownDataset& s) { return s.index == dataset; });
  const SceneDataset& loaded = scene.datasets.at(dataset);
  if (!loaded.data)
    throw Error(ErrorCode::NotFound, "dataset '" + scene.project.datasets[dataset].name +
                                         "' has no data: " + loaded.problem);
  const Extent e = loaded.data->extent();
  if (at != shown.end())
    return {e, voxelToWorld(e, at->spacing, at->placement)};
  const glm::dvec3 spacing = loaded.data->spacing();
  return {e, voxelToWorld(
                 e, spacing,
                 placementOf(scene.project.datasets[dataset].placement, *loaded.data, spacing))};
}

namespace {

// Adds to `jobs` what view `v` lacks and `jobs` does not list yet.
void addMissing(const ProjectScene& scene, std::size_t v, std::vector<PlacementJob>& jobs) {
  if (!viewNeedsPlacing(scene, v))
    return;
  const WorldGrid grid = viewGrid(scene, v);
  const std::vector<ShownDataset> shown = shownDatasets(scene, v);
  for (const ShownDataset& d : shown) {
    const glm::dmat4 toVoxel = worldToVoxelOf(shown, d.index);
    for (std::size_t c = 0; c < d.data->channelCount(); ++c) {
      const Volume& source = d.data->volume(c, scene.project.datasets[d.index].frame);
      std::vector<double> key = PlacedVolumes::key(source, toVoxel, grid);
      const bool listed = std::any_of(jobs.begin(), jobs.end(),
                                      [&](const PlacementJob& j) { return j.key == key; });
      if (!listed && !scene.placed->contains(key))
        jobs.push_back({&source, toVoxel, grid, std::move(key), source.lifetime()});
    }
  }
}

}  // namespace

std::vector<PlacementJob> missingPlacements(const ProjectScene& scene) {
  std::vector<PlacementJob> jobs;
  for (std::size_t v = 0; v < scene.project.views.size(); ++v)
    addMissing(scene, v, jobs);
  return jobs;
}

std::vector<PlacementJob> missingPlacements(const ProjectScene& scene, std::size_t view) {
  std::vector<PlacementJob> jobs;
  if (view < scene.project.views.size())
    addMissing(scene, view, jobs);
  return jobs;
}

namespace {

// `e` again, naming the scene's project file first when it has one.
[[noreturn]] void rethrowInProject(const std::filesystem::path& file, const Error& e) {
  if (file.empty() || e.path() == file)
    throw e;
  throw Error(e.code(), file, e.what());
}

// A number as the project file writes it: 1.5, 690.
std::string numberText(double value) {
  std::ostringstream text;
  text << value;
  return text.str();
}

FrameRequest requestOfView(const ProjectScene& scene, std::size_t viewIndex, std::size_t width,
                           std::size_t height, WhenMissing missing);

}  // namespace

ProjectScene loadProjectScene(Project project, const std::filesystem::path& file,
                              const UserDefaults& defaults,
                              const std::function<bool(double)>& progress) {
  try {
    ProjectScene scene = loadScene(std::move(project), defaults, progress);
    scene.file = file;
    return scene;
  } catch (const Error& e) {
    rethrowInProject(file, e);
  }
}

FrameRequest viewRequest(const ProjectScene& scene, std::size_t viewIndex, std::size_t width,
                         std::size_t height, WhenMissing missing) {
  try {
    return requestOfView(scene, viewIndex, width, height, missing);
  } catch (const Error& e) {
    rethrowInProject(scene.file, e);
  }
}

namespace {

FrameRequest requestOfView(const ProjectScene& scene, std::size_t viewIndex, std::size_t width,
                           std::size_t height, WhenMissing missing) {
  const Project& p = scene.project;
  const std::string viewName = "View " + std::to_string(viewIndex + 1);
  const std::string viewPlace = "views[" + std::to_string(viewIndex) + "] (" + viewName + ")";
  if (viewIndex >= p.views.size()) {
    throw Error(ErrorCode::InvalidArgument, "the project has " + std::to_string(p.views.size()) +
                                                " views; there is no " + viewName);
  }
  const ProjectView& view = p.views[viewIndex];
  FrameRequest r;
  r.width = width;
  r.height = height;
  r.view = view.settings;
  const bool placing = viewNeedsPlacing(scene, viewIndex);
  const WorldGrid grid = placing ? viewGrid(scene, viewIndex) : WorldGrid{};
  const std::vector<ShownDataset> shown = shownDatasets(scene, viewIndex);
  // Layer order counts channels across the view's datasets, in order; the
  // channels of skipped datasets leave it.
  std::vector<std::ptrdiff_t> renumber;  // old layer index to new, -1 if gone
  std::size_t layers = 0;
  const glm::vec3 centre = viewDataCentre(scene, viewIndex);
  for (std::size_t d : view.datasets) {
    const SceneDataset& loaded = scene.datasets.at(d);
    const ProjectDataset& ds = p.datasets.at(d);
    if (!loaded.data) {
      if (missing == WhenMissing::Skip) {
        renumber.insert(renumber.end(), ds.channels.size(), -1);
        continue;
      }
      throw Error(ErrorCode::NotFound, viewName + " shows dataset '" + ds.name +
                                           "', which has no data: " + loaded.problem);
    }
    const Dataset& data = *loaded.data;
    const glm::dmat4 worldToVoxel = placing ? worldToVoxelOf(shown, d) : glm::dmat4(1.0);
    // The grid the channels are drawn on, where region masks are made.
    VoxelGrid drawn{grid.extent, glm::translate(glm::dmat4(1.0), grid.origin) *
                                     glm::scale(glm::dmat4(1.0), grid.spacing)};
    if (!placing)
      drawn = {data.extent(), glm::inverse(worldToVoxelOf(shown, d))};
    const std::size_t firstOfDataset = r.channels.size();
    std::vector<std::size_t> channelOf;  // the data channel of each request channel
    for (std::size_t c = 0; c < data.channelCount(); ++c) {
      const auto layer = static_cast<std::ptrdiff_t>(layers++);
      renumber.push_back(layer);
      const Volume& own = data.volume(c, ds.frame);
      const Volume* volume = placing ? &scene.placed->get(own, worldToVoxel, grid) : &own;
      if (!channelHasParts(ds, c)) {
        r.channels.push_back({volume, ds.channels.at(c), nullptr, layer});
        channelOf.push_back(c);
        continue;
      }
      const std::size_t before = r.channels.size();
      for (const ChannelPart& part : channelParts(scene, d, c, drawn, centre))
        r.channels.push_back({volume, part.settings, part.keep, layer});
      if (r.channels.size() == before) {  // every part hidden: the layer stays, empty
        ChannelSettings hidden = ds.channels.at(c);
        hidden.visible = false;
        r.channels.push_back({volume, hidden, nullptr, layer});
      }
      channelOf.resize(r.channels.size() - firstOfDataset, c);
    }
    // Each time point's own display range, where a channel asks for it.
    for (std::size_t i = firstOfDataset; i < r.channels.size(); ++i) {
      const std::size_t c = channelOf[i - firstOfDataset];
      if (!ds.channels.at(c).levelsPerTimePoint)
        continue;
      const auto [low, high] = scene.levels->range(data.volume(c, ds.frame));
      r.channels[i].settings.rangeMin = low;
      r.channels[i].settings.rangeMax = high;
    }
    for (std::size_t i = firstOfDataset; i < r.channels.size(); ++i) {
      const ChannelSettings& s = r.channels[i].settings;
      if (!(s.rangeMax > s.rangeMin)) {
        throw Error(ErrorCode::InvalidArgument,
                    "datasets[" + std::to_string(d) + "].channels[" +
                        std::to_string(channelOf[i - firstOfDataset]) + "]: range_max " +
                        numberText(s.rangeMax) + " is not above range_min " +
                        numberText(s.rangeMin) + "; set range_max above range_min");
      }
    }
  }
  // A coarser level of a pyramid looks like its finest: opacity is
  // measured against the finest spacing of what is shown.
  double opacity = 0.0;
  bool coarse = false;
  for (const ShownDataset& s : shown) {
    const glm::dvec3 own = s.data->spacing();
    const glm::dvec3 finest = s.data->finestSpacing().value_or(own);
    coarse = coarse || s.data->finestSpacing().has_value();
    const glm::dvec3 world = finest * (s.spacing.x / own.x);  // in the view's unit
    const double smallest = std::min({world.x, world.y, world.z});
    opacity = opacity == 0.0 ? smallest : std::min(opacity, smallest);
  }
  if (coarse)
    r.opacitySpacing = static_cast<float>(opacity);
  scene.placed->endRequest();  // also when no view resamples any more
  scene.regions->endRequest();
  if (layers == 0) {
    // In the file's words where there is a file to mend.
    const bool inFile = !scene.file.empty();
    if (!view.datasets.empty()) {
      throw Error(ErrorCode::InvalidArgument,
                  (inFile ? viewPlace : viewName) + " shows no dataset that has data");
    }
    throw Error(ErrorCode::InvalidArgument,
                inFile ? viewPlace + " shows no dataset: list the datasets it shows in \"datasets\""
                       : viewName + " shows nothing");
  }
  std::vector<std::size_t> order;
  for (std::size_t layer : r.view.layerOrder) {
    if (layer < renumber.size() && renumber[layer] >= 0)
      order.push_back(static_cast<std::size_t>(renumber[layer]));
  }
  r.view.layerOrder = std::move(order);
  // The grid's voxel 0 in the world frame places the meshes against it.
  r.gridOrigin = placing ? glm::vec3(grid.origin) : glm::vec3(0.0f);
  if (!placing && !shown.empty())
    r.gridOrigin = glm::vec3(shown.front().placement.offset);
  // Data that hold a box of their level: the camera frames, and the
  // bounding box shows, the whole.
  if (std::any_of(shown.begin(), shown.end(),
                  [](const ShownDataset& s) { return s.data->levelBox().has_value(); })) {
    const WorldBox whole = viewDataBox(scene, viewIndex);
    r.dataBox = MeshBounds{glm::vec3(whole.min), glm::vec3(whole.max)};
  }
  for (std::size_t m : view.meshes) {
    const ProjectMesh& pm = p.meshes.at(m);
    const SceneMesh& loaded = scene.meshes.at(m);
    if (!pm.settings.visible || !loaded.mesh)
      continue;
    RenderMesh rm;
    rm.mesh = loaded.mesh.get();
    rm.bounds = loaded.bounds;
    rm.toWorld = meshToWorld(pm.settings, loaded.bounds, centre);
    rm.color = pm.settings.color;
    rm.opacity = pm.settings.opacity;
    rm.lighting = pm.settings.lighting;
    r.meshes.push_back(rm);
  }
  return r;
}

}  // namespace

WorldBox viewDataBox(const ProjectScene& scene, std::size_t view) {
  const ProjectView& v = scene.project.views.at(view);
  bool any = false;
  WorldBox box;
  for (std::size_t d : v.datasets) {
    const SceneDataset& loaded = scene.datasets.at(d);
    if (!loaded.data)
      continue;
    const ProjectDataset& ds = scene.project.datasets[d];
    const WorldBox b = worldBox(loaded.data->wholeExtent(), loaded.data->spacing(), ds.placement);
    box.min = any ? glm::min(box.min, b.min) : b.min;
    box.max = any ? glm::max(box.max, b.max) : b.max;
    any = true;
  }
  return box;
}

glm::vec3 viewDataCentre(const ProjectScene& scene, std::size_t view) {
  const WorldBox box = viewDataBox(scene, view);
  return glm::vec3(0.5 * (box.min + box.max));
}

CameraSettings startingCamera(const ProjectScene& scene, std::size_t view,
                              const UserDefaults& defaults) {
  ViewSettings settings;
  for (std::size_t d : scene.project.views.at(view).datasets) {
    if (viewNeedsPlacing(scene, view))
      break;  // zoom 1 frames them all
    if (scene.datasets.at(d).data) {
      settings.camera.zoom =
          framingZoom(*scene.datasets[d].data, scene.project.datasets[d].channels,
                      scene.project.datasets[d].frame);
      break;
    }
  }
  apply(defaults.view, settings);
  return settings.camera;
}

Image renderView(Renderer& renderer, const ProjectScene& scene, std::size_t view, std::size_t width,
                 std::size_t height, WhenMissing missing) {
  return renderer.render(viewRequest(scene, view, width, height, missing));
}

namespace {

// Copies `tile` into `image` at (x0, y0).
void blit(Image& image, const Image& tile, std::size_t x0, std::size_t y0) {
  for (std::size_t y = 0; y < tile.height && y0 + y < image.height; ++y) {
    const std::size_t n = std::min(tile.width, image.width - x0);
    std::copy_n(tile.pixel(0, y), n * 4, image.pixel(x0, y0 + y));
  }
}

void fill(Image& image, glm::vec3 colour) {
  for (std::size_t i = 0; i < image.width * image.height; ++i) {
    for (int k = 0; k < 3; ++k) {
      image.rgba[i * 4 + static_cast<std::size_t>(k)] =
          static_cast<std::uint8_t>(std::clamp(colour[k], 0.0f, 1.0f) * 255.0f + 0.5f);
    }
    image.rgba[i * 4 + 3] = 255;
  }
}

}  // namespace

Image renderLayout(Renderer& renderer, const ProjectScene& scene, std::size_t width,
                   std::size_t height, WhenMissing missing) {
  const Project& p = scene.project;
  const std::size_t cols = layoutColumns(p.layout), rows = layoutRows(p.layout);
  const std::size_t count = std::min(layoutViewCount(p.layout), p.views.size());
  if (count == 0)
    rethrowInProject(scene.file, Error(ErrorCode::InvalidArgument,
                                       "the project has no views: list them in \"views\""));
  if (count == 1)
    return renderView(renderer, scene, 0, width, height, missing);
  const std::size_t cellW = width / cols, cellH = height / rows;
  if (cellW == 0 || cellH == 0)
    rethrowInProject(scene.file,
                     Error(ErrorCode::InvalidArgument, "the image is too small for the layout"));
  Image image(width, height);
  fill(image, p.views.front().settings.background);
  for (std::size_t v = 0; v < count; ++v) {
    const Image tile = renderView(renderer, scene, v, cellW, cellH, missing);
    blit(image, tile, (v % cols) * cellW, (v / cols) * cellH);
  }
  return image;
}

Image contactSheet(const std::vector<Image>& images, std::size_t cellHeight, std::size_t gap,
                   glm::vec3 background) {
  if (images.empty() || cellHeight == 0)
    throw Error(ErrorCode::InvalidArgument, "a sheet needs at least one image");
  std::vector<std::size_t> widths;
  std::size_t total = 0;
  for (const Image& im : images) {
    const double scale = static_cast<double>(cellHeight) / static_cast<double>(im.height);
    widths.push_back(std::max<std::size_t>(
        1, static_cast<std::size_t>(std::lround(static_cast<double>(im.width) * scale))));
    total += widths.back();
  }
  total += gap * (images.size() + 1);
  Image sheet(total, cellHeight + 2 * gap);
  fill(sheet, background);
  std::size_t x0 = gap;
  for (std::size_t i = 0; i < images.size(); ++i) {
    const Image& im = images[i];
    // Box-filtered resampling: each target pixel averages the source
    // pixels it covers, so shrinking does not alias.
    for (std::size_t y = 0; y < cellHeight; ++y) {
      const std::size_t sy0 = y * im.height / cellHeight;
      const std::size_t sy1 = std::max(sy0 + 1, (y + 1) * im.height / cellHeight);
      for (std::size_t x = 0; x < widths[i]; ++x) {
        const std::size_t sx0 = x * im.width / widths[i];
        const std::size_t sx1 = std::max(sx0 + 1, (x + 1) * im.width / widths[i]);
        unsigned sum[4] = {0, 0, 0, 0};
        unsigned n = 0;
        for (std::size_t sy = sy0; sy < sy1 && sy < im.height; ++sy) {
          for (std::size_t sx = sx0; sx < sx1 && sx < im.width; ++sx, ++n) {
            for (int k = 0; k < 4; ++k)
              sum[k] += im.pixel(sx, sy)[k];
          }
        }
        std::uint8_t* out = sheet.pixel(x0 + x, gap + y);
        for (int k = 0; k < 4; ++k)
          out[k] = static_cast<std::uint8_t>(n ? (sum[k] + n / 2) / n : 0);
      }
    }
    x0 += widths[i] + gap;
  }
  return sheet;
}

}  // namespace fluxel

#pragma once

#include <chrono>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/Dataset.h"
#include "core/Image.h"
#include "core/Project.h"
#include "core/WorldFrame.h"
#include "io/ReadOptions.h"
#include "io/UserConfig.h"
#include "render/FrameRequest.h"
#include "scene/Regions.h"

namespace fluxel {

// A project with its data in memory: what `fluxel render` draws and what the
// viewer shows. A dataset whose files are missing stays in the project with
// its settings; it only has no voxels, and says why.
struct SceneDataset {
  std::optional<Dataset> data;
  std::string problem;  // why there is no data
};

// Volumes of datasets resampled onto a view's world grid, reused while
// their source, placement and grid stay (viewRequest). Entries not used by
// the last 16 requests for over 30 s are dropped, and those whose source
// was freed (a time point a streamed series let go).
class PlacedVolumes {
 public:
  // What identifies a resampled volume: the source (id, version), the
  // mapping and the grid.
  static std::vector<double> key(const Volume& source, const glm::dmat4& worldToVoxel,
                                 const WorldGrid& grid);
  // The resampled volume, made here when missing.
  const Volume& get(const Volume& source, const glm::dmat4& worldToVoxel, const WorldGrid& grid);
  // Made elsewhere (on a worker thread, see missingPlacements).
  bool contains(const std::vector<double>& key) const { return entries_.count(key) > 0; }
  void put(const std::vector<double>& key, std::unique_ptr<Volume> volume,
           std::weak_ptr<const void> source);
  void endRequest();
  std::size_t size() const { return entries_.size(); }

 private:
  struct Entry {
    std::unique_ptr<Volume> volume;
    std::weak_ptr<const void> source;
    std::uint64_t lastRequest = 0;
    std::chrono::steady_clock::time_point lastUse;
  };
  std::map<std::vector<double>, Entry> entries_;
  std::uint64_t request_ = 0;
};

// The auto levels of time points drawn with levels_per_time_point, by
// volume (id and version), each computed once and dropped with its volume.
class TimePointLevels {
 public:
  // The display range (low, high) auto levels give `volume`.
  std::pair<float, float> range(const Volume& volume);
  std::size_t size() const { return entries_.size(); }

 private:
  struct Entry {
    std::pair<float, float> range;
    std::weak_ptr<const void> life;
  };
  std::map<std::pair<std::uint64_t, std::uint64_t>, Entry> entries_;
};

// A mesh of the project in memory, or why there is none (its file is
// missing or unreadable); shared, as meshes never change once made.
struct SceneMesh {
  std::shared_ptr<const TriangleMesh> mesh;
  MeshBounds bounds;
  std::string problem;
};

struct ProjectScene {
  Project project;
  std::vector<SceneDataset> datasets;  // parallel to project.datasets
  std::vector<SceneMesh> meshes;       // parallel to project.meshes
  // Shared, not copied with a request: the scene is const where it draws.
  std::shared_ptr<PlacedVolumes> placed = std::make_shared<PlacedVolumes>();
  std::shared_ptr<RegionCache> regions = std::make_shared<RegionCache>();
  std::shared_ptr<TimePointLevels> levels = std::make_shared<TimePointLevels>();
  // The project file the scene was read from (loadProjectScene), named by
  // the errors of its views; empty when none.
  std::filesystem::path file;
};

// True when a view's datasets must be resampled onto one world grid to be
// drawn together: they differ in extent, spacing or placement, or one is
// rotated. Datasets without data are left out.
bool viewNeedsPlacing(const ProjectScene& scene, std::size_t view);

// A dataset's own voxel grid in the world frame of a view (its spacing in
// the view's unit, its placement): where its voxel (i, j, k) is.
VoxelGrid datasetGrid(const ProjectScene& scene, std::size_t view, std::size_t dataset);

// The world grid of a view's datasets (core/WorldFrame.h), spacings in the
// first dataset's unit.
WorldGrid viewGrid(const ProjectScene& scene, std::size_t view);

// A volume a view needs resampled that scene.placed does not hold yet. The
// source stays the scene's: run `resample(*source, worldToVoxel, grid)`
// anywhere while the scene keeps its data, then put() it under `key`.
struct PlacementJob {
  const Volume* source = nullptr;
  glm::dmat4 worldToVoxel{1.0};
  WorldGrid grid;
  std::vector<double> key;
  std::weak_ptr<const void> life;  // the source's (Volume::lifetime)
};
// Every such volume of every view, each once; or of one view only.
std::vector<PlacementJob> missingPlacements(const ProjectScene& scene);
std::vector<PlacementJob> missingPlacements(const ProjectScene& scene, std::size_t view);

// Reads a data source as the project describes it (reader overrides
// included); throws Error naming the file. A time series is streamed
// (Dataset::streamed, within defaultFrameBudget() of io/MemoryBudget.h)
// where its reader can read a time point alone; time point `frame` is then
// resident, and the next one is being read.
Dataset openSource(const DataSource& source, ReadOptions read = {}, std::size_t frame = 0);

// Makes the time point each dataset shows resident (ProjectDataset::frame is
// the one place it is chosen) and reads the next one ahead: `step` time
// points on, wrapping around when `wrap` (a looping player); 0 reads none
// ahead. The second form reads ahead what `upcoming` (the next movie frame's
// project) shows. A dataset that cannot read its time point keeps the one
// it had and the error is thrown.
void showTimePoints(ProjectScene& scene, int step = 1, bool wrap = false);
void showTimePoints(ProjectScene& scene, const Project& upcoming);

// The settings a channel of freshly opened data starts from: what the data
// suggest (auto levels, Fiji colours), then the user's defaults on top.
std::vector<ChannelSettings> startingChannelSettings(const Dataset& data,
                                                     const UserDefaults& defaults,
                                                     std::size_t frame = 0);

// Loads every dataset of the project; missing or unreadable data are noted
// in SceneDataset::problem, not thrown. Channel settings are completed when
// the data have more channels than the project describes (with the
// starting settings) and are never dropped when it has fewer. `progress`
// hears the fraction read of all datasets; returning false stops the load
// with Error(Cancelled), the one error thrown.
ProjectScene loadScene(Project project, const UserDefaults& defaults = {},
                       const std::function<bool(double)>& progress = {});

// loadScene of a project read from `file`: the scene keeps the file's name,
// and an error loading the project or drawing one of its views names the
// file before the problem (Error::path() is the project file).
ProjectScene loadProjectScene(Project project, const std::filesystem::path& file,
                              const UserDefaults& defaults = {},
                              const std::function<bool(double)>& progress = {});

// (Re)loads dataset `index` of the scene's project, as loadScene does.
void loadDataset(ProjectScene& scene, std::size_t index, const UserDefaults& defaults = {},
                 std::function<bool(double)> progress = {});

// The triangles of a mesh source: the part of a mesh file, or the shape
// made; throws Error naming the file (or the missing part).
TriangleMesh openMeshSource(const MeshSource& source, std::function<bool(double)> progress = {});

// (Re)loads mesh `index` of the scene's project; a problem is noted in
// SceneMesh::problem, not thrown (Cancelled excepted).
void loadMesh(ProjectScene& scene, std::size_t index, std::function<bool(double)> progress = {});

// Meshes made ready off the scene (on a worker thread), then added: every
// part of a mesh file (an Amira HyperSurface's materials, each a mesh of
// its own, in the file's colours), or one shape.
struct PreparedMeshes {
  std::vector<ProjectMesh> meshes;
  std::vector<SceneMesh> loaded;
  std::vector<std::string> notes;  // what the reader said (skipped patches…)
};
PreparedMeshes prepareMeshFile(const std::string& path, std::function<bool(double)> progress = {});
// A shape `size` across centred on `centre` (world coordinates, µm).
PreparedMeshes prepareShape(ShapeKind kind, glm::vec3 size, glm::vec3 centre);
// Appends the meshes to the project and shows them in `views` (every view
// when empty); returns the index of the first.
std::size_t addPreparedMeshes(ProjectScene& scene, PreparedMeshes prepared,
                              const std::vector<std::size_t>& views = {});

// The box a view's data cover in the world frame, all of each level where a
// dataset holds a box of it (Dataset::levelBox); empty for a view without data.
WorldBox viewDataBox(const ProjectScene& scene, std::size_t view);
// Its centre: what a mesh's flip mirrors about, and where a new shape goes.
glm::vec3 viewDataCentre(const ProjectScene& scene, std::size_t view);

// Opens data, appends it to the scene as a dataset and, when the scene has
// no view yet, a view showing it (starting from the user's view defaults).
std::size_t addDataset(ProjectScene& scene, DataSource source, const UserDefaults& defaults = {});

// addDataset in two halves, so that the slow one (reading, auto levels,
// exposure) can run on a worker thread while the scene stays with the UI:
// prepare touches no scene; add is quick.
struct PreparedDataset {
  DataSource source;  // paths made absolute
  Dataset data;
  std::vector<ChannelSettings> channels;
};
PreparedDataset prepareDataset(DataSource source, const UserDefaults& defaults = {},
                               std::function<bool(double)> progress = {});
std::size_t addPrepared(ProjectScene& scene, PreparedDataset prepared,
                        const UserDefaults& defaults = {});

// What a view does with a dataset that has no data: fail naming it (the
// command line), or draw the others (the viewer, which notes what is
// missing). Layer order then counts the channels that remain.
enum class WhenMissing : std::uint8_t { Fail, Skip };

// One frame of a view: the channels of all its datasets (a channel with
// culling or region looks as its parts, scene/Regions.h), and its visible
// meshes placed by their transforms (core/Mesh.h, meshToWorld). Datasets of one
// extent, spacing and placement are drawn from their own voxels; otherwise
// every dataset is resampled onto the view's world grid (viewGrid, cached
// in scene.placed), so that all renderers draw them together, in depth
// order, placed by their spacing and placement. Throws Error naming a
// missing file, a view that shows nothing or a channel's empty display
// range by its place in the project ("views[0] (View 1)", numbered from 1
// as the viewer shows them, "datasets[0].channels[1]"), after the project
// file when the scene has one.
FrameRequest viewRequest(const ProjectScene& scene, std::size_t view, std::size_t width,
                         std::size_t height, WhenMissing missing = WhenMissing::Fail);

// The camera a view starts from: zoomed to frame what its first dataset
// with data shows (framingZoom; zoom 1, framing them all, when several
// datasets are placed in one grid), then the user's view defaults.
CameraSettings startingCamera(const ProjectScene& scene, std::size_t view,
                              const UserDefaults& defaults = {});

// A view, or every view of the layout tiled into one image (views beyond
// the project's are left as background).
Image renderView(Renderer& renderer, const ProjectScene& scene, std::size_t view, std::size_t width,
                 std::size_t height, WhenMissing missing = WhenMissing::Fail);
Image renderLayout(Renderer& renderer, const ProjectScene& scene, std::size_t width,
                   std::size_t height, WhenMissing missing = WhenMissing::Fail);

// Images side by side in one row, each scaled to `cellHeight` rows, with a
// gap of `gap` pixels: the comparison sheet of `fluxel apply`.
Image contactSheet(const std::vector<Image>& images, std::size_t cellHeight, std::size_t gap,
                   glm::vec3 background);

}  // namespace fluxel

#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <QObject>
#include <QStringList>
#include <QUndoStack>

#include "core/SettingsSchema.h"
#include "render/FrameRequest.h"
#include "scene/MovieRender.h"
#include "scene/ProjectScene.h"

namespace fluxel {
class BrickCache;
}

namespace fluxel::app {

// A channel as a view shows it: in the view's order (the order layer_order
// counts in), with the name and colour the panels show.
struct ViewChannel {
  std::size_t dataset = 0, channel = 0;
  QString name;
  glm::vec3 color{1.0f};
};

// The viewer's model: the project with its data, the file it came from, the
// selection, and undo for every parameter change. Widgets read it and change
// it only through these functions, which emit the signals views redraw on.
class Session : public QObject {
  Q_OBJECT

 public:
  explicit Session(QObject* parent = nullptr);
  ~Session() override;

  const ProjectScene& scene() const { return scene_; }
  const std::filesystem::path& projectPath() const { return projectPath_; }
  QUndoStack& undoStack() { return undo_; }
  // Undo steps kept; older ones are dropped.
  static constexpr int kUndoLimit = 1000;
  // Changes not yet saved: undo steps since the save, or data relocated.
  bool modified() const { return !undo_.isClean() || relocated_; }

  // Open data as a new dataset (shown in the first view; an undo step), or
  // replace everything with a project. Throw Error with a readable message.
  void openData(const std::vector<std::string>& paths, bool filesAreChannels = false);
  // Returns the notes to show: missing data files, newer format.
  std::vector<std::string> openProject(const std::filesystem::path& path);
  // The same on a worker thread, one load at a time: loadProgress while it
  // reads, then loadFinished with an error message, or empty once the data
  // are in (a project first sends projectOpened with its notes).
  // `series`: the image of a file holding several (Reader::listSeries).
  void openDataInBackground(const std::vector<std::string>& paths, bool filesAreChannels = false,
                            std::optional<std::size_t> series = std::nullopt);
  void openSourceInBackground(const DataSource& source);
  // The data of the last load, when it failed on a truncated file that its
  // reader can salvage: opened again with DataSource::salvage, what is
  // readable comes in and its notes say what was dropped. Cleared by the
  // next load.
  const std::optional<DataSource>& salvageable() const { return salvageable_; }
  void openProjectInBackground(const std::filesystem::path& path);
  bool loading() const { return loader_ != nullptr; }
  // Pyramids (OME-Zarr) open at their coarsest level, for a first picture
  // at once; then the detail the views need (scene/ViewDetail.h: the level
  // whose voxels are about a pixel, all of it where it fits a quarter of
  // the memory setting, else the part the views see) is read in the
  // background and replaces it. Views say their size in pixels here.
  void setViewSize(std::size_t view, std::size_t width, std::size_t height);
  // What the views show of pyramids, for the status bar: "s.ome.zarr:
  // level 5 of 0–5, reading level 2 (40%)", "s.ome.zarr: level 2 of 0–5";
  // empty without pyramids.
  QString detailStatus() const { return detailStatus_; }
  bool refining() const { return refiner_ != nullptr || refineScheduled_; }  // or about to
  // Datasets of other grids being resampled onto a view's world grid (in
  // the background, with progress and cancel like a load), or about to be.
  bool placing() const { return placing_ || placeScheduled_; }
  void cancelLoading();
  void saveProject(const std::filesystem::path& path);

  // Views: the one the view form edits, a new one (a copy of the active
  // one, up to four; the layout follows), and synchronized rotation.
  std::size_t activeView() const { return activeView_; }
  void setActiveView(std::size_t view);
  // Both are undo steps.
  void addView();
  // Closes the active view (never the last one); the layout follows.
  void closeView();
  // Both are undo steps (the views that snap to the active one get their
  // cameras back on undo).
  void setSynchronized(bool on);
  // What synchronized views share besides rotation.
  void setSyncShares(bool zoom, bool pan);
  // How many views move when `view`'s camera moves: itself and, when it is
  // synchronized, the other synchronized views (they share one frame budget).
  std::size_t viewsMovingWith(std::size_t view) const;
  // True when a camera move of `source` moves `view` too.
  bool follows(std::size_t view, std::size_t source) const;
  // Shows or hides a dataset in a view, as an undo step. Datasets of other
  // sizes and spacings are placed in one world frame (scene/ProjectScene.h).
  void setDatasetShown(std::size_t view, std::size_t dataset, bool shown);
  // Only this channel of the view's datasets visible (an undo step).
  void showOnly(std::size_t dataset, std::size_t channel);
  // A dataset's name in the panels and the project (an undo step).
  void renameDataset(std::size_t dataset, const std::string& name);
  // Takes a dataset out of the project and its views (an undo step; undo
  // puts it back with its data).
  void removeDataset(std::size_t dataset);
  // Where a dataset sits in the world frame (an undo step).
  void setPlacement(std::size_t dataset, const Placement& placement);
  void applyPlacement(std::size_t dataset, const Placement& placement);
  // Points a dataset at new files and reads them (missing data found
  // elsewhere); its settings stay. Throws Error when they cannot be read.
  void relocateDataset(std::size_t dataset, const std::vector<std::string>& paths);
  bool synchronized() const;

  // Meshes (core/Mesh.h): mesh files read on the loader thread as data are
  // (every part of an Amira HyperSurface is a mesh of its own), shown in the
  // active view, all of one load as one undo step; meshesOpened then gives
  // the reader's notes. Throws Error while another load runs.
  void openMeshesInBackground(const std::vector<std::string>& paths);
  // A closed shape at the centre of the active view's data, a quarter of
  // their smallest side across (an undo step); throws Error when the view
  // shows no data.
  void addShape(ShapeKind kind);
  // Takes a mesh out of the project and its views, the views' indices
  // renumbered (an undo step; undo puts it back).
  void removeMesh(std::size_t mesh);
  // Points a mesh whose file moved at `path` and reads it; throws Error
  // (the mesh keeps its old source) when that fails. Not an undo step, as
  // relocating data is not: the project has changed and asks to be saved.
  void relocateMesh(std::size_t mesh, const std::string& path);
  void renameMesh(std::size_t mesh, const std::string& name);
  // Shows or hides a mesh in a view (an undo step).
  void setMeshShown(std::size_t view, std::size_t mesh, bool shown);
  bool meshShown(std::size_t view, std::size_t mesh) const;
  // One key of a mesh's settings, as channel settings are.
  void setMeshSetting(std::size_t mesh, const std::string& key, const SettingValue& value);
  // Moves from the mouse: each shows at once, and the moves from the first
  // to finishMeshMove() are one undo step.
  void moveMesh(std::size_t mesh, const MeshSettings& settings);
  void finishMeshMove();
  // The centre of a mesh's bounds in the world frame of `view`, as placed.
  glm::vec3 meshCentre(std::size_t view, std::size_t mesh) const;

  // Regions (scene/Regions.h): the inside of a mesh, or the voxels of a
  // label in a label volume, on a dataset's grid. Culling hides channels
  // inside or outside one; a channel's look may differ inside each. All are
  // undo steps.
  // Hides `channels` ((dataset, channel) pairs) inside or outside mesh
  // `mesh`, adding the mesh as a region of their datasets where it is not
  // one yet.
  void cullWithMesh(std::size_t mesh, CullMode mode,
                    const std::vector<std::pair<std::size_t, std::size_t>>& channels);
  // Adds the inside of mesh `mesh` as a region of every dataset of the
  // active view (where it is not one yet); returns how many were added.
  std::size_t useMeshAsRegion(std::size_t mesh);
  // Adds a label volume's labels (one region each) to a dataset; throws
  // Error naming the file.
  std::size_t importLabelRegions(std::size_t dataset, const std::string& path);
  // Takes a region out: looks in it go, channels culled by it are not.
  void removeRegion(std::size_t dataset, std::size_t region);
  // Channel `channel` culled inside or outside `region` (or not: None).
  void setCulling(std::size_t dataset, std::size_t channel, CullMode mode, std::size_t region);
  // The region whose look the channel form edits, with the channel
  // selected; none: the channel's own settings.
  std::optional<std::size_t> selectedRegion() const { return region_; }
  void selectRegion(std::size_t dataset, std::size_t channel, std::size_t region);
  // One key of a channel's look inside a region (merging like channel
  // settings), and the look taken back to the channel's own.
  void setRegionSetting(std::size_t dataset, std::size_t channel, std::size_t region,
                        const std::string& key, const SettingValue& value);
  void resetRegionLook(std::size_t dataset, std::size_t channel, std::size_t region);

  // The name a channel is shown by: its name in the file, or "Channel N".
  QString channelName(std::size_t dataset, std::size_t channel) const;
  // The channels of a view's datasets, in the view's order.
  std::vector<ViewChannel> viewChannels(std::size_t view) const;

  // The channel the property panel edits.
  std::size_t selectedDataset() const { return dataset_; }
  std::size_t selectedChannel() const { return channel_; }
  void select(std::size_t dataset, std::size_t channel);
  // The mesh the mesh panel and the mouse's mesh moves act on, instead of
  // the channel; none when a channel is selected.
  std::optional<std::size_t> selectedMesh() const { return mesh_; }
  void selectMesh(std::size_t mesh);

  // Settings changes, undoable. Consecutive changes of one continuous key
  // (a slider being dragged) merge into one undo step.
  void setChannelSetting(std::size_t dataset, std::size_t channel, const std::string& key,
                         const SettingValue& value);
  void setViewSetting(std::size_t view, const std::string& key, const SettingValue& value);
  // A channel's settings all at once (reset, a preset), as one undo step.
  void setChannel(std::size_t dataset, std::size_t channel, const ChannelSettings& settings);
  // The settings the channel started from: the data's defaults and the
  // user's, auto exposure included.
  ChannelSettings startingSettings(std::size_t dataset, std::size_t channel) const;
  void applyChannel(std::size_t dataset, std::size_t channel, const ChannelSettings& settings);
  // Camera moves from the mouse: not undo steps, but synchronized views follow.
  void setCamera(std::size_t view, const CameraSettings& camera);
  // The camera a view started from: framed on its data, the user's view
  // defaults applied; the projection stays as it is.
  void resetCamera(std::size_t view);

  // The frame of a view as it shows now: the project's state, or the movie
  // frame being previewed (the project itself stays as it is).
  FrameRequest request(std::size_t view, std::size_t width, std::size_t height);

  // Time series: the most time points a dataset has (1 for still data), the
  // one shown, and a step to another (every dataset shows it, or its last
  // when it has fewer). Not an undo step, as a camera move is not; views
  // draw the new time point at interactive quality, then refine. A
  // streamed series reads the time point `ahead` steps on meanwhile
  // (wrapping around for a looping player).
  std::size_t timePoints() const;
  std::size_t timePoint() const;
  void setTimePoint(std::size_t point, int ahead = 1, bool wrap = false);

  // The project's movie (core/Movie.h), or the one a new movie starts
  // from: a turn of 360° about the screen's vertical axis in 6 s at 30 fps.
  MovieSpec movie() const;
  bool hasMovie() const { return scene_.project.movie.has_value(); }
  // The movie changed (an undo step; an edit of one continuous field merges).
  void setMovie(const MovieSpec& movie, const QString& text);
  void applyMovie(const std::optional<MovieSpec>& movie);
  // Draws and writes the movie (scene/MovieRender.h) on this thread, the
  // encoding on another; `progress` may cancel (Error(Cancelled)).
  MovieStats renderMovie(const MovieOutput& output, std::size_t width, std::size_t height,
                         const std::function<bool(std::size_t, std::size_t)>& progress);
  // Views show frame k of the movie instead of the project while set.
  void setMoviePreview(std::optional<std::size_t> frame);
  const std::optional<std::size_t>& moviePreview() const { return moviePreview_; }
  // The slice views' point (voxels of the active view's grid), marked in the
  // active view while the slices show; none otherwise.
  void setSliceMarker(std::optional<glm::vec3> point);
  const std::optional<glm::vec3>& sliceMarker() const { return sliceMarker_; }

  // Applied by the undo commands.
  void applyChannelSetting(std::size_t dataset, std::size_t channel, const std::string& key,
                           const SettingValue& value);
  void applyViewSetting(std::size_t view, const std::string& key, const SettingValue& value);
  void applyDatasetShown(std::size_t view, std::size_t dataset, bool shown);
  struct ViewsState {
    std::vector<ProjectView> views;
    ViewLayout layout = ViewLayout::Single;
    std::size_t active = 0;
    ViewSync sync;
  };
  ViewsState viewsState() const;
  void applyViews(const ViewsState& state);
  // A dataset taken out (returned, with its views' lists before), or put
  // back at `index`.
  struct RemovedDataset {
    ProjectDataset project;
    SceneDataset loaded;
    std::vector<ProjectView> viewsBefore;
    bool letGo = false;  // its voxels were let go: put back, it is read again
  };
  RemovedDataset takeDataset(std::size_t index);
  void putDataset(std::size_t index, RemovedDataset removed);
  // A dataset an undo step holds taken out (for undo or redo), and no more.
  // Past a quarter of the memory setting (else of the memory available),
  // the voxels of the oldest are let go; they are read again from their
  // files when a step puts the dataset back.
  void park(RemovedDataset& removed);
  void unpark(RemovedDataset& removed);
  // The voxels the undo history holds of datasets taken out.
  std::size_t undoHeldBytes() const;
  void applyDatasetName(std::size_t dataset, const std::string& name);
  void applyMeshSetting(std::size_t mesh, const std::string& key, const SettingValue& value);
  void applyMeshSettings(std::size_t mesh, const MeshSettings& settings);
  // The meshes and the meshes each view shows: what mesh undo steps put back.
  struct MeshesState {
    std::vector<ProjectMesh> project;
    std::vector<SceneMesh> loaded;
    std::vector<std::vector<std::size_t>> views;  // per view, as ProjectView::meshes
    std::optional<std::size_t> selected;          // the mesh selected, if one is
  };
  MeshesState meshesState() const;
  void applyMeshes(const MeshesState& state);
  // The state without mesh `index`: the views' indices above it move down.
  static MeshesState withoutMesh(MeshesState state, std::size_t index);
  // Every dataset's regions, looks and culling: what region undo steps put
  // back.
  struct DatasetRegions {
    std::vector<ProjectRegion> regions;
    std::vector<std::vector<RegionLook>> looks;
    std::vector<std::pair<CullMode, std::size_t>> culls;  // per channel
  };
  struct RegionsState {
    std::vector<DatasetRegions> datasets;
    std::optional<std::size_t> selected;
  };
  RegionsState regionsState() const;
  void applyRegions(const RegionsState& state);

 signals:
  void structureChanged();  // datasets, channels or views added or replaced
  void settingsChanged();   // a value changed: redraw
  // The camera of `view` moved under the mouse (synchronized views follow).
  void cameraMoved(std::size_t view);
  // Voxels are about to be freed or replaced (a dataset relocated, removed,
  // a project opened): work reading them must stop first.
  void dataAboutToChange();
  void selectionChanged();
  void activeViewChanged();
  void loadProgress(double fraction);
  void loadFinished(const QString& error);
  void placingStarted(const QString& message);
  void placingFinished(const QString& error);
  void projectOpened(const QStringList& notes);
  // Meshes read and added (what the reader noted, if anything).
  void meshesOpened(const QStringList& names, const QStringList& notes);
  // A mesh moved under the mouse: the views showing it draw at
  // interactive quality.
  void meshMoved(std::size_t mesh);
  // Another time point shows (every view draws it at interactive quality).
  void timeChanged(std::size_t point);
  void movieChanged();
  void detailChanged();  // detailStatus() changed

 private:
  ProjectScene scene_;
  std::filesystem::path projectPath_;
  std::vector<RemovedDataset*> parked_;  // oldest first; outlives undo_, whose steps unpark
  QUndoStack undo_;
  // Datasets put back without their voxels are read again, one at a time
  // on the loader thread.
  bool rereadScheduled_ = false;
  // Calls `work` once from the event loop, however often asked before it
  // runs (`scheduled` says it is asked).
  void soon(bool& scheduled, void (Session::*work)());
  void rereadLater();
  void rereadNext();
  std::size_t dataset_ = 0, channel_ = 0;
  std::optional<std::size_t> mesh_;
  std::optional<std::size_t> region_;  // of the selected channel's dataset
  void pushRegions(RegionsState after, const QString& text);
  // The state without region `region` of `dataset`: looks in it dropped,
  // channels culled by it no longer culled, indices above it moved down.
  void dropRegion(RegionsState& state, std::size_t dataset, std::size_t region) const;
  // Without the regions of mesh `mesh`, the mesh indices above it moved
  // down (the mesh is being removed); false when nothing changed.
  bool dropMeshRegions(RegionsState& state, std::size_t mesh) const;
  // The mesh being moved by the mouse, and its settings when it started.
  std::optional<std::pair<std::size_t, MeshSettings>> meshMove_;
  // While a mesh is dragged, the box each view framed when the drag began:
  // the camera holds still under the mouse (FrameRequest::framing).
  std::vector<std::optional<MeshBounds>> heldFraming_;
  void addMeshes(PreparedMeshes prepared, const QString& text);
  std::size_t activeView_ = 0;
  bool relocated_ = false;
  std::optional<glm::vec3> sliceMarker_;
  std::optional<std::size_t> moviePreview_;
  bool placing_ = false, placeScheduled_ = false, placingCancelled_ = false;
  std::string placingProblem_;  // why the last placing did not finish
  void placeLater();
  // Stops a placing in progress without adopting it (its sources are about
  // to go); the next change places again.
  void stopPlacing();
  void placeInBackground();
  void adopt(PreparedDataset prepared);
  void adoptScene(ProjectScene scene, const std::filesystem::path& path);
  // Runs `work` on the loader thread, then `adoptResult` here; false when a
  // load is already running.
  bool startLoading(std::function<void(const std::function<bool(double)>&)> work,
                    std::function<void()> adoptResult);

  class Loader;
  Loader* loader_ = nullptr;
  // Reading finer levels of pyramids (SessionDetail.cpp), one at a time,
  // beside the loader.
  struct Refining;
  Loader* refiner_ = nullptr;
  std::unique_ptr<Refining> refining_;
  std::map<std::size_t, std::pair<std::size_t, std::size_t>> viewSizes_;  // by view
  // Bricks of the pyramids read in parts, by path (SessionDetail.cpp).
  std::map<std::string, std::shared_ptr<BrickCache>> brickCaches_;
  // The display range and luminance auto levels gave each channel of a
  // dataset opened here (by its files): while a channel keeps them, a finer
  // level of a pyramid brings its own.
  struct AutoLook {
    float rangeMin, rangeMax, luminance;
    bool operator==(const AutoLook&) const = default;
  };
  std::map<std::vector<std::string>, std::vector<AutoLook>> autoLooks_;
  static std::vector<AutoLook> looksOf(const std::vector<ChannelSettings>& channels);
  QString detailStatus_;
  bool refineScheduled_ = false;
  void refineLater();
  void refineNext();
  void stopRefining();
  void updateDetailStatus();
  std::optional<DataSource> loadingSource_, salvageable_;
  std::uint64_t loadJob_ = 0;
};

}  // namespace fluxel::app

#include "app/Session.h"
#include "app/SessionLoader.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <new>
#include <optional>
#include <variant>

#include <QThread>

#include <QUndoCommand>

#include "app/StateCommand.h"
#include "app/ViewerDefaults.h"
#include "core/Error.h"
#include "io/ProjectFile.h"
#include "io/ReaderRegistry.h"
#include "io/UserConfig.h"
#include "process/Resample.h"

namespace fluxel::app {

namespace {

// One settings change; merges with the next change of the same key when the
// value is continuous (a number or a vector: a slider or spin box being
// dragged). Each pick of a choice, a flag, a colour or a layer order is its
// own step.
class SetSettingCommand : public QUndoCommand {
 public:
  enum Target { Channel, View, Mesh };
  SetSettingCommand(Session& session, Target target, std::size_t a, std::size_t b, std::string key,
                    SettingType type, SettingValue before, SettingValue after)
      : session_(session),
        target_(target),
        a_(a),
        b_(b),
        key_(std::move(key)),
        continuous_(type == SettingType::Float || type == SettingType::Vector),
        before_(std::move(before)),
        after_(std::move(after)) {
    setText(QString::fromStdString(key_));
  }
  void redo() override { put(after_); }
  void undo() override { put(before_); }
  int id() const override { return 1; }
  bool mergeWith(const QUndoCommand* other) override {
    const auto* o = dynamic_cast<const SetSettingCommand*>(other);
    if (!o || o->target_ != target_ || o->a_ != a_ || o->b_ != b_ || o->key_ != key_ ||
        !continuous_)
      return false;
    after_ = o->after_;
    return true;
  }

 private:
  void put(const SettingValue& v) {
    if (target_ == Channel)
      session_.applyChannelSetting(a_, b_, key_, v);
    else if (target_ == View)
      session_.applyViewSetting(a_, key_, v);
    else
      session_.applyMeshSetting(a_, key_, v);
  }
  Session& session_;
  Target target_;
  std::size_t a_, b_;
  std::string key_;
  bool continuous_;
  SettingValue before_, after_;
};

// A whole channel replaced: reset, preset.
class SetChannelCommand : public QUndoCommand {
 public:
  SetChannelCommand(Session& session, std::size_t dataset, std::size_t channel,
                    ChannelSettings before, ChannelSettings after, const QString& text)
      : session_(session), dataset_(dataset), channel_(channel), before_(before), after_(after) {
    setText(text);
  }
  void redo() override { session_.applyChannel(dataset_, channel_, after_); }
  void undo() override { session_.applyChannel(dataset_, channel_, before_); }

 private:
  Session& session_;
  std::size_t dataset_, channel_;
  ChannelSettings before_, after_;
};

// Views added or closed: the views, their layout and the active one.
using ViewsCommand = StateCommand<Session::ViewsState, &Session::applyViews>;

// A dataset shown in or taken out of a view.
class ShowDatasetCommand : public QUndoCommand {
 public:
  ShowDatasetCommand(Session& session, std::size_t view, std::size_t dataset, bool shown)
      : session_(session), view_(view), dataset_(dataset), shown_(shown) {
    setText(shown ? Session::tr("show dataset") : Session::tr("hide dataset"));
  }
  void redo() override { session_.applyDatasetShown(view_, dataset_, shown_); }
  void undo() override { session_.applyDatasetShown(view_, dataset_, !shown_); }

 private:
  Session& session_;
  std::size_t view_, dataset_;
  bool shown_;
};

// A dataset removed from the project; undo puts it back, data and all.
class RemoveDatasetCommand : public QUndoCommand {
 public:
  RemoveDatasetCommand(Session& session, std::size_t dataset)
      : session_(session), dataset_(dataset) {
    setText(Session::tr("remove dataset"));
  }
  ~RemoveDatasetCommand() override { session_.unpark(removed_); }
  void redo() override {
    removed_ = session_.takeDataset(dataset_);
    session_.park(removed_);
  }
  void undo() override {
    session_.unpark(removed_);
    session_.putDataset(dataset_, std::move(removed_));
  }

 private:
  Session& session_;
  std::size_t dataset_;
  Session::RemovedDataset removed_;
};

// A dataset opened into the session: undo takes it out (keeping its data
// for redo) and gives the views back as they were. Undo runs in order, so
// the views are exactly as this step left them when it is undone.
class AddDatasetCommand : public QUndoCommand {
 public:
  AddDatasetCommand(Session& session, std::size_t dataset, Session::ViewsState before,
                    Session::ViewsState after, const QString& name)
      : session_(session), dataset_(dataset), before_(std::move(before)), after_(std::move(after)) {
    setText(Session::tr("open %1").arg(name));
  }
  ~AddDatasetCommand() override { session_.unpark(removed_); }
  void redo() override {
    if (first_) {  // the session has just added it
      first_ = false;
      return;
    }
    session_.unpark(removed_);
    session_.putDataset(dataset_, std::move(removed_));
    session_.applyViews(after_);
  }
  void undo() override {
    removed_ = session_.takeDataset(dataset_);
    session_.park(removed_);
    session_.applyViews(before_);
  }

 private:
  Session& session_;
  std::size_t dataset_;
  Session::ViewsState before_, after_;
  Session::RemovedDataset removed_;
  bool first_ = true;
};

// One property of a dataset (its name, its placement) changed: `apply`
// puts either value in place.
template <typename Value>
class DatasetValueCommand : public QUndoCommand {
 public:
  using Apply = void (Session::*)(std::size_t, const Value&);
  DatasetValueCommand(Session& session, Apply apply, std::size_t dataset, Value before, Value after,
                      const QString& text)
      : session_(session),
        apply_(apply),
        dataset_(dataset),
        before_(std::move(before)),
        after_(std::move(after)) {
    setText(text);
  }
  void redo() override { (session_.*apply_)(dataset_, after_); }
  void undo() override { (session_.*apply_)(dataset_, before_); }

 private:
  Session& session_;
  Apply apply_;
  std::size_t dataset_;
  Value before_, after_;
};

}  // namespace

void Session::setPlacement(std::size_t dataset, const Placement& placement) {
  const Placement before = scene_.project.datasets.at(dataset).placement;
  if (before == placement)
    return;
  undo_.push(new DatasetValueCommand<Placement>(*this, &Session::applyPlacement, dataset, before,
                                                placement, tr("place dataset")));
}

void Session::setChannel(std::size_t dataset, std::size_t channel,
                         const ChannelSettings& settings) {
  const ChannelSettings before = scene_.project.datasets.at(dataset).channels.at(channel);
  undo_.push(new SetChannelCommand(*this, dataset, channel, before, settings, tr("channel")));
}

void Session::applyChannel(std::size_t dataset, std::size_t channel,
                           const ChannelSettings& settings) {
  scene_.project.datasets.at(dataset).channels.at(channel) = settings;
  emit settingsChanged();
}

ChannelSettings Session::startingSettings(std::size_t dataset, std::size_t channel) const {
  const SceneDataset& sd = scene_.datasets.at(dataset);
  if (!sd.data)
    throw Error(ErrorCode::NotFound, sd.problem);
  return startingChannelSettings(*sd.data, readViewerDefaults(),
                                 scene_.project.datasets[dataset].frame)
      .at(channel);
}

Session::Session(QObject* parent) : QObject(parent) {
  // Hours of editing must not grow memory without bound: the oldest steps
  // go (a removed dataset's step holds its voxels).
  undo_.setUndoLimit(kUndoLimit);
  // Pyramids open at their coarsest level; the level the views need is
  // read after (SessionDetail.cpp).
  setDefaultDetailPixels(1);
  // Every change may bring datasets of other grids into a view: their
  // resampled volumes are made in the background. A change after a
  // cancelled placing tries again.
  auto changed = [this] {
    placingCancelled_ = false;
    placeLater();
  };
  connect(this, &Session::structureChanged, this, changed);
  connect(this, &Session::settingsChanged, this, [this] {
    if (!placing_)
      placeLater();
  });
  connect(&undo_, &QUndoStack::indexChanged, this, changed);
  // A pyramid put back (undo, redo) or reloaded reads the level the views
  // need again; the status bar follows the datasets.
  connect(this, &Session::structureChanged, this, [this] { refineLater(); });
  // Zoomed in, a view may need a finer level.
  connect(this, &Session::settingsChanged, this, [this] { refineLater(); });
  connect(this, &Session::cameraMoved, this, [this] { refineLater(); });
}

void Session::openData(const std::vector<std::string>& paths, bool filesAreChannels) {
  DataSource source;
  source.paths = paths;
  source.filesAreChannels = filesAreChannels;
  adopt(prepareDataset(source, readViewerDefaults()));
}

void Session::adopt(PreparedDataset prepared) {
  const ViewsState before = viewsState();
  const bool noView = scene_.project.views.empty();
  addPrepared(scene_, std::move(prepared), readViewerDefaults());
  {
    const ProjectDataset& fresh = scene_.project.datasets.back();
    autoLooks_[fresh.source.paths] = looksOf(fresh.channels);
  }
  // Meshes opened before any data join the first view with them.
  if (noView && !scene_.project.views.empty()) {
    ProjectView& view = scene_.project.views.front();
    for (std::size_t m = 0; m < scene_.project.meshes.size(); ++m)
      view.meshes.push_back(m);
  }
  // A dataset opened later joins the first view, placed in its world frame
  // beside what it shows.
  const std::size_t added = scene_.project.datasets.size() - 1;
  ProjectView& first = scene_.project.views.front();
  if (std::find(first.datasets.begin(), first.datasets.end(), added) == first.datasets.end()) {
    first.datasets.push_back(added);
    // Several grids in one view: the camera frames them all.
    if (viewNeedsPlacing(scene_, 0))
      first.settings.camera.zoom = startingCamera(scene_, 0, readViewerDefaults()).zoom;
  }
  dataset_ = added;
  channel_ = 0;
  // An undo step: the project has changed, and undo takes the data out.
  // The first data of an untitled session are where it starts: nothing to
  // save yet.
  const bool starting = added == 0 && projectPath_.empty() && undo_.count() == 0;
  undo_.push(new AddDatasetCommand(*this, added, before, viewsState(),
                                   QString::fromStdString(scene_.project.datasets[added].name)));
  if (starting)
    undo_.setClean();
  emit structureChanged();
  emit selectionChanged();
  emit settingsChanged();
}

std::vector<std::string> Session::openProject(const std::filesystem::path& path) {
  OpenedProject opened = readProject(path);
  std::vector<std::string> notes = opened.notes;
  for (const MissingData& m : opened.missing)
    notes.push_back("Data file missing: " + m.path);
  ProjectScene scene = loadScene(std::move(opened.project), readViewerDefaults());
  for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
    if (!scene.meshes[m].mesh)
      notes.push_back("Mesh " + scene.project.meshes[m].name +
                      " not drawn: " + scene.meshes[m].problem);
  }
  adoptScene(std::move(scene), path);
  return notes;
}

void Session::adoptScene(ProjectScene scene, const std::filesystem::path& path) {
  emit dataAboutToChange();
  scene_ = std::move(scene);
  projectPath_ = path;
  relocated_ = false;
  undo_.clear();
  dataset_ = channel_ = 0;
  mesh_.reset();
  meshMove_.reset();
  activeView_ = 0;
  emit structureChanged();
  emit selectionChanged();
  emit settingsChanged();
}

void Session::saveProject(const std::filesystem::path& path) {
  writeProject(scene_.project, path);
  projectPath_ = path;
  relocated_ = false;
  undo_.setClean();
}

void Session::setActiveView(std::size_t view) {
  if (view == activeView_ || view >= scene_.project.views.size())
    return;
  activeView_ = view;
  emit activeViewChanged();
}

namespace {

ViewLayout layoutFor(std::size_t views) {
  return views <= 1 ? ViewLayout::Single : views == 2 ? ViewLayout::SideBySide : ViewLayout::Grid;
}

}  // namespace

void Session::addView() {
  const Project& p = scene_.project;
  if (p.views.empty() || p.views.size() >= 4)
    return;
  ViewsState after{p.views, {}, 0, p.sync};
  after.views.push_back(p.views[activeView_]);
  after.layout = layoutFor(after.views.size());
  after.active = after.views.size() - 1;
  undo_.push(new ViewsCommand(*this, viewsState(), after, tr("new view")));
}

void Session::closeView() {
  const Project& p = scene_.project;
  if (p.views.size() <= 1)
    return;
  ViewsState after{p.views, {}, 0, p.sync};
  after.views.erase(after.views.begin() + static_cast<std::ptrdiff_t>(activeView_));
  after.layout = layoutFor(after.views.size());
  after.active = std::min(activeView_, after.views.size() - 1);
  undo_.push(new ViewsCommand(*this, viewsState(), after, tr("close view")));
}

Session::ViewsState Session::viewsState() const {
  return {scene_.project.views, scene_.project.layout, activeView_, scene_.project.sync};
}

void Session::applyViews(const ViewsState& state) {
  scene_.project.views = state.views;
  scene_.project.layout = state.layout;
  scene_.project.sync = state.sync;
  activeView_ = state.active;
  emit structureChanged();
  emit activeViewChanged();
  emit settingsChanged();
}

void Session::setDatasetShown(std::size_t view, std::size_t dataset, bool shown) {
  const auto& list = scene_.project.views.at(view).datasets;
  if (shown == (std::find(list.begin(), list.end(), dataset) != list.end()))
    return;
  undo_.push(new ShowDatasetCommand(*this, view, dataset, shown));
}

void Session::applyDatasetShown(std::size_t view, std::size_t dataset, bool shown) {
  auto& list = scene_.project.views.at(view).datasets;
  const auto at = std::find(list.begin(), list.end(), dataset);
  if (shown == (at != list.end()))
    return;
  if (shown) {
    list.push_back(dataset);
    std::sort(list.begin(), list.end());
  } else {
    list.erase(at);
  }
  emit structureChanged();
  emit settingsChanged();
}

namespace {

// The views of `state` with the active one's camera shared as `state.sync` says.
void snapCameras(Session::ViewsState& state, std::size_t active) {
  Project snapped;
  snapped.views = std::move(state.views);
  snapped.sync = state.sync;
  synchronizeViews(snapped, active);
  state.views = std::move(snapped.views);
}

}  // namespace

void Session::setSynchronized(bool on) {
  ViewsState after = viewsState();
  for (ProjectView& v : after.views)
    v.synchronized = on;
  after.sync.rotation = true;
  snapCameras(after, activeView_);
  undo_.push(new ViewsCommand(*this, viewsState(), std::move(after),
                              on ? tr("synchronize views") : tr("unsynchronize views")));
}

void Session::setSyncShares(bool zoom, bool pan) {
  ViewsState after = viewsState();
  after.sync.zoom = zoom;
  after.sync.pan = pan;
  snapCameras(after, activeView_);
  undo_.push(new ViewsCommand(*this, viewsState(), std::move(after), tr("synchronize cameras")));
}

bool Session::follows(std::size_t view, std::size_t source) const {
  const auto& views = scene_.project.views;
  if (view == source)
    return true;
  return view < views.size() && source < views.size() && views[view].synchronized &&
         views[source].synchronized;
}

std::size_t Session::viewsMovingWith(std::size_t view) const {
  std::size_t n = 0;
  for (std::size_t v = 0; v < scene_.project.views.size(); ++v)
    n += follows(v, view) ? 1 : 0;
  return std::max<std::size_t>(1, n);
}

bool Session::synchronized() const {
  const auto& views = scene_.project.views;
  return views.size() > 1 && std::all_of(views.begin(), views.end(),
                                         [](const ProjectView& v) { return v.synchronized; });
}

void Session::select(std::size_t dataset, std::size_t channel) {
  if (dataset == dataset_ && channel == channel_ && !mesh_ && !region_)
    return;
  dataset_ = dataset;
  channel_ = channel;
  mesh_.reset();
  region_.reset();
  emit selectionChanged();
}

namespace {

// What setting `key` of `owner` to `value` changes: the value before and
// the setting's type, or nothing when it is the value already. Throws
// Error(InvalidArgument) for an unknown key or a value out of range.
struct SettingChange {
  SettingValue before;
  SettingType type;
};
template <typename Owner>
std::optional<SettingChange> settingChange(const std::vector<Setting<Owner>>& schema,
                                           const Owner& owner, const std::string& key,
                                           const SettingValue& value) {
  const auto* s = findSetting(schema, key);
  if (!s)
    throw Error(ErrorCode::InvalidArgument, "unknown setting '" + key + "'");
  checkSetting(*s, value);
  SettingValue before = s->get(owner);
  if (formatSetting(before) == formatSetting(value))
    return std::nullopt;
  return SettingChange{std::move(before), s->type};
}

}  // namespace

void Session::setMeshSetting(std::size_t mesh, const std::string& key, const SettingValue& value) {
  if (const auto change =
          settingChange(meshSettingsSchema(), scene_.project.meshes.at(mesh).settings, key, value))
    undo_.push(new SetSettingCommand(*this, SetSettingCommand::Mesh, mesh, 0, key, change->type,
                                     change->before, value));
}

void Session::setChannelSetting(std::size_t dataset, std::size_t channel, const std::string& key,
                                const SettingValue& value) {
  // The display range never empties: a bound moved onto or past the other
  // pushes it along (one step), as the two ends of Fiji's B&C do, so that
  // the views keep drawing and the saved project opens.
  if ((key == "range_min" || key == "range_max") && std::holds_alternative<double>(value)) {
    ChannelSettings s = scene_.project.datasets.at(dataset).channels.at(channel);
    const auto v = static_cast<float>(std::get<double>(value));
    const auto& data = scene_.datasets.at(dataset).data;
    const float gap =
        data && data->type() == VoxelType::Float32 ? std::max(1e-6f, 1e-6f * std::abs(v)) : 1.0f;
    const bool pushes = key == "range_min" ? v >= s.rangeMax : v <= s.rangeMin;
    if (pushes) {
      (key == "range_min" ? s.rangeMin : s.rangeMax) = v;
      if (key == "range_min")
        s.rangeMax = v + gap;
      else
        s.rangeMin = v - gap;
      setChannel(dataset, channel, s);
      return;
    }
  }
  if (const auto change =
          settingChange(channelSettingsSchema(),
                        scene_.project.datasets.at(dataset).channels.at(channel), key, value))
    undo_.push(new SetSettingCommand(*this, SetSettingCommand::Channel, dataset, channel, key,
                                     change->type, change->before, value));
}

void Session::setViewSetting(std::size_t view, const std::string& key, const SettingValue& value) {
  if (const auto change =
          settingChange(viewSettingsSchema(), scene_.project.views.at(view).settings, key, value))
    undo_.push(new SetSettingCommand(*this, SetSettingCommand::View, view, 0, key, change->type,
                                     change->before, value));
}

void Session::applyChannelSetting(std::size_t dataset, std::size_t channel, const std::string& key,
                                  const SettingValue& value) {
  findSetting(channelSettingsSchema(), key)
      ->set(scene_.project.datasets.at(dataset).channels.at(channel), value);
  emit settingsChanged();
}

void Session::applyViewSetting(std::size_t view, const std::string& key,
                               const SettingValue& value) {
  findSetting(viewSettingsSchema(), key)->set(scene_.project.views.at(view).settings, value);
  synchronizeViews(scene_.project, view);
  emit settingsChanged();
}

void Session::setCamera(std::size_t view, const CameraSettings& camera) {
  scene_.project.views.at(view).settings.camera = camera;
  synchronizeViews(scene_.project, view);
  emit cameraMoved(view);
  emit settingsChanged();
}

void Session::resetCamera(std::size_t view) {
  CameraSettings camera = startingCamera(scene_, view, readViewerDefaults());
  camera.projection = scene_.project.views.at(view).settings.camera.projection;
  scene_.project.views[view].settings.camera = camera;
  synchronizeViews(scene_.project, view);
  emit settingsChanged();
}

void Session::showOnly(std::size_t dataset, std::size_t channel) {
  const auto& views = scene_.project.views;
  std::vector<std::size_t> datasets = {dataset};
  if (activeView_ < views.size())
    datasets = views[activeView_].datasets;
  undo_.beginMacro(tr("show only %1").arg(channelName(dataset, channel)));
  for (std::size_t d : datasets) {
    for (std::size_t c = 0; c < scene_.project.datasets.at(d).channels.size(); ++c)
      setChannelSetting(d, c, "visible", d == dataset && c == channel);
  }
  setChannelSetting(dataset, channel, "visible", true);
  undo_.endMacro();
}

void Session::renameDataset(std::size_t dataset, const std::string& name) {
  const std::string before = scene_.project.datasets.at(dataset).name;
  if (name.empty() || name == before)
    return;
  undo_.push(new DatasetValueCommand<std::string>(*this, &Session::applyDatasetName, dataset,
                                                  before, name, tr("rename dataset")));
}

void Session::removeDataset(std::size_t dataset) {
  if (dataset >= scene_.project.datasets.size())
    return;
  undo_.push(new RemoveDatasetCommand(*this, dataset));
}

QString Session::channelName(std::size_t dataset, std::size_t channel) const {
  const auto& info = scene_.datasets.at(dataset).data;
  if (info && channel < info->channelCount() && !info->channels()[channel].name.empty())
    return QString::fromStdString(info->channels()[channel].name);
  return tr("Channel %1").arg(channel + 1);
}

std::vector<ViewChannel> Session::viewChannels(std::size_t view) const {
  std::vector<ViewChannel> channels;
  if (view >= scene_.project.views.size())
    return channels;
  const auto& shown = scene_.project.views[view].datasets;
  for (std::size_t d : shown) {
    const ProjectDataset& ds = scene_.project.datasets.at(d);
    for (std::size_t c = 0; c < ds.channels.size(); ++c) {
      QString name = channelName(d, c);
      if (shown.size() > 1)
        name = QString::fromStdString(ds.name) + " · " + name;
      channels.push_back({d, c, name, ds.channels[c].color});
    }
  }
  return channels;
}

}  // namespace fluxel::app

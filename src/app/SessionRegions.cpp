// The session's regions: culling with meshes, regions from meshes and label
// volumes, and channel looks inside them, each an undo step.
#include <algorithm>

#include <QUndoCommand>

#include "app/Session.h"
#include "app/StateCommand.h"
#include "core/Error.h"
#include "scene/Regions.h"

namespace fluxel::app {

namespace {

using RegionsCommand = StateCommand<Session::RegionsState, &Session::applyRegions>;

// A look's key changed inside a region: merges with the next change of the
// same key while it is continuous (a slider dragged), as channel settings do.
class RegionLookCommand : public QUndoCommand {
 public:
  RegionLookCommand(Session& session, Session::RegionsState before, Session::RegionsState after,
                    std::string key, bool continuous)
      : session_(session),
        before_(std::move(before)),
        after_(std::move(after)),
        key_(std::move(key)),
        continuous_(continuous) {
    setText(QString::fromStdString("region " + key_));
  }
  void redo() override { session_.applyRegions(after_); }
  void undo() override { session_.applyRegions(before_); }
  int id() const override { return 2; }
  bool mergeWith(const QUndoCommand* other) override {
    const auto* o = dynamic_cast<const RegionLookCommand*>(other);
    if (!o || o->key_ != key_ || !continuous_)
      return false;
    after_ = o->after_;
    return true;
  }

 private:
  Session& session_;
  Session::RegionsState before_, after_;
  std::string key_;
  bool continuous_;
};

// The region of dataset `ds` made from mesh `mesh`, added when missing.
std::size_t meshRegion(Session::DatasetRegions& ds, std::size_t mesh) {
  for (std::size_t r = 0; r < ds.regions.size(); ++r) {
    if (ds.regions[r].source.mesh == mesh)
      return r;
  }
  ProjectRegion region;
  region.source.mesh = mesh;
  ds.regions.push_back(region);
  return ds.regions.size() - 1;
}

}  // namespace

Session::RegionsState Session::regionsState() const {
  RegionsState state;
  for (const ProjectDataset& ds : scene_.project.datasets) {
    DatasetRegions d;
    d.regions = ds.regions;
    d.looks = ds.regionLooks;
    for (const ChannelSettings& s : ds.channels)
      d.culls.emplace_back(s.cull, s.cullRegion);
    state.datasets.push_back(std::move(d));
  }
  state.selected = region_;
  return state;
}

void Session::applyRegions(const RegionsState& state) {
  auto& datasets = scene_.project.datasets;
  for (std::size_t d = 0; d < datasets.size() && d < state.datasets.size(); ++d) {
    ProjectDataset& ds = datasets[d];
    const DatasetRegions& from = state.datasets[d];
    ds.regions = from.regions;
    ds.regionLooks = from.looks;
    for (std::size_t c = 0; c < ds.channels.size() && c < from.culls.size(); ++c) {
      ds.channels[c].cull = from.culls[c].first;
      ds.channels[c].cullRegion = from.culls[c].second;
    }
  }
  region_ = state.selected;
  if (region_ && (dataset_ >= datasets.size() || *region_ >= datasets[dataset_].regions.size()))
    region_.reset();
  emit structureChanged();
  emit selectionChanged();
  emit settingsChanged();
}

void Session::pushRegions(RegionsState after, const QString& text) {
  undo_.push(new RegionsCommand(*this, regionsState(), std::move(after), text));
}

void Session::cullWithMesh(std::size_t mesh, CullMode mode,
                           const std::vector<std::pair<std::size_t, std::size_t>>& channels) {
  if (mesh >= scene_.project.meshes.size() || channels.empty())
    return;
  RegionsState after = regionsState();
  for (const auto& [d, c] : channels) {
    if (d >= after.datasets.size() || c >= after.datasets[d].culls.size())
      continue;
    const std::size_t r = meshRegion(after.datasets[d], mesh);
    after.datasets[d].culls[c] = {mode, r};
  }
  pushRegions(std::move(after),
              mode == CullMode::Inside ? tr("cull inside mesh") : tr("cull outside mesh"));
}

std::size_t Session::useMeshAsRegion(std::size_t mesh) {
  if (mesh >= scene_.project.meshes.size() || activeView_ >= scene_.project.views.size())
    return 0;
  RegionsState after = regionsState();
  std::size_t added = 0;
  for (std::size_t d : scene_.project.views[activeView_].datasets) {
    const std::size_t before = after.datasets.at(d).regions.size();
    meshRegion(after.datasets[d], mesh);
    added += after.datasets[d].regions.size() - before;
  }
  if (added > 0)
    pushRegions(std::move(after), tr("use mesh as region"));
  return added;
}

std::size_t Session::importLabelRegions(std::size_t dataset, const std::string& path) {
  if (dataset >= scene_.project.datasets.size())
    throw Error(ErrorCode::InvalidArgument, "no dataset to add regions to");
  const std::vector<ProjectRegion> labels = labelRegions(path, {}, false);
  RegionsState after = regionsState();
  auto& regions = after.datasets[dataset].regions;
  regions.insert(regions.end(), labels.begin(), labels.end());
  pushRegions(std::move(after), tr("import label regions"));
  return labels.size();
}

void Session::removeRegion(std::size_t dataset, std::size_t region) {
  if (dataset >= scene_.project.datasets.size() ||
      region >= scene_.project.datasets[dataset].regions.size())
    return;
  RegionsState after = regionsState();
  dropRegion(after, dataset, region);
  pushRegions(std::move(after), tr("remove region"));
}

void Session::dropRegion(RegionsState& state, std::size_t dataset, std::size_t region) const {
  DatasetRegions& ds = state.datasets.at(dataset);
  ds.regions.erase(ds.regions.begin() + static_cast<std::ptrdiff_t>(region));
  for (std::vector<RegionLook>& looks : ds.looks) {
    std::erase_if(looks, [region](const RegionLook& l) { return l.region == region; });
    for (RegionLook& l : looks)
      l.region -= l.region > region ? 1 : 0;
  }
  for (auto& [mode, r] : ds.culls) {
    if (mode != CullMode::None && r == region)
      mode = CullMode::None;
    r -= r > region ? 1 : 0;
  }
  if (dataset == dataset_ && state.selected) {
    if (*state.selected == region)
      state.selected.reset();
    else if (*state.selected > region)
      --*state.selected;
  }
}

bool Session::dropMeshRegions(RegionsState& state, std::size_t mesh) const {
  bool changed = false;
  for (std::size_t d = 0; d < state.datasets.size(); ++d) {
    for (std::size_t r = state.datasets[d].regions.size(); r-- > 0;) {
      std::optional<std::size_t>& m = state.datasets[d].regions[r].source.mesh;
      if (m && *m == mesh) {
        dropRegion(state, d, r);
        changed = true;
      } else if (m && *m > mesh) {
        --*m;
        changed = true;
      }
    }
  }
  return changed;
}

void Session::setCulling(std::size_t dataset, std::size_t channel, CullMode mode,
                         std::size_t region) {
  RegionsState after = regionsState();
  if (dataset >= after.datasets.size() || channel >= after.datasets[dataset].culls.size())
    return;
  after.datasets[dataset].culls[channel] = {mode, region};
  pushRegions(std::move(after), tr("culling"));
}

void Session::selectRegion(std::size_t dataset, std::size_t channel, std::size_t region) {
  if (dataset >= scene_.project.datasets.size() ||
      channel >= scene_.project.datasets[dataset].channels.size() ||
      region >= scene_.project.datasets[dataset].regions.size())
    return;
  if (dataset == dataset_ && channel == channel_ && !mesh_ && region_ == region)
    return;
  dataset_ = dataset;
  channel_ = channel;
  mesh_.reset();
  region_ = region;
  emit selectionChanged();
}

void Session::setRegionSetting(std::size_t dataset, std::size_t channel, std::size_t region,
                               const std::string& key, const SettingValue& value) {
  if (!regionLookKeyAllowed(key))
    throw Error(ErrorCode::InvalidArgument, "culling is the channel's, not a region's");
  const auto* s = findSetting(channelSettingsSchema(), key);
  if (!s)
    throw Error(ErrorCode::InvalidArgument, "unknown setting '" + key + "'");
  checkSetting(*s, value);
  const ProjectDataset& pd = scene_.project.datasets.at(dataset);
  if (formatSetting(s->get(regionSettings(pd, channel, region))) == formatSetting(value))
    return;
  RegionsState after = regionsState();
  ProjectDataset scratch;  // the look edited through the project's own rule
  scratch.channels = pd.channels;
  scratch.regionLooks = after.datasets.at(dataset).looks;
  setRegionLook(scratch, channel, region, key, value);
  after.datasets[dataset].looks = scratch.regionLooks;
  const bool continuous = s->type == SettingType::Float || s->type == SettingType::Vector;
  undo_.push(new RegionLookCommand(*this, regionsState(), std::move(after), key, continuous));
}

void Session::resetRegionLook(std::size_t dataset, std::size_t channel, std::size_t region) {
  RegionsState after = regionsState();
  if (dataset >= after.datasets.size() || channel >= after.datasets[dataset].looks.size())
    return;
  auto& looks = after.datasets[dataset].looks[channel];
  const std::size_t before = looks.size();
  std::erase_if(looks, [region](const RegionLook& l) { return l.region == region; });
  if (looks.size() != before)
    pushRegions(std::move(after), tr("reset region look"));
}

}  // namespace fluxel::app

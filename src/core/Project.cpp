#include "core/Project.h"

#include <algorithm>
#include <iterator>

#include "core/Error.h"

namespace fluxel {

std::size_t layoutViewCount(ViewLayout layout) {
  return layoutColumns(layout) * layoutRows(layout);
}

std::size_t layoutColumns(ViewLayout layout) {
  return layout == ViewLayout::Single ? 1 : 2;
}

std::size_t layoutRows(ViewLayout layout) {
  return layout == ViewLayout::Grid ? 2 : 1;
}

const std::vector<std::string_view>& layoutNames() {
  static const std::vector<std::string_view> names = {"1", "2", "4"};
  return names;
}

void synchronizeViews(Project& project, std::size_t from) {
  if (from >= project.views.size() || !project.views[from].synchronized)
    return;
  const CameraSettings& source = project.views[from].settings.camera;
  for (std::size_t i = 0; i < project.views.size(); ++i) {
    ProjectView& view = project.views[i];
    if (i == from || !view.synchronized)
      continue;
    CameraSettings& camera = view.settings.camera;
    if (project.sync.rotation)
      camera.rotation = source.rotation;
    if (project.sync.zoom)
      camera.zoom = source.zoom;
    if (project.sync.pan) {
      camera.panX = source.panX;
      camera.panY = source.panY;
    }
  }
}

namespace {

template <typename Owner>
SettingsPatch captureWith(const std::vector<Setting<Owner>>& schema, const Owner& settings,
                          const std::vector<std::string_view>& keys) {
  SettingsPatch patch;
  for (const Setting<Owner>& s : schema) {
    if (keys.empty() || std::find(keys.begin(), keys.end(), s.key) != keys.end())
      patch.values.emplace_back(std::string(s.key), s.get(settings));
  }
  return patch;
}

template <typename Owner>
void applyWith(const std::vector<Setting<Owner>>& schema, const SettingsPatch& patch,
               Owner& settings) {
  Owner result = settings;  // all or nothing
  for (const auto& [key, value] : patch.values) {
    const Setting<Owner>* s = findSetting(schema, key);
    if (!s)
      throw Error(ErrorCode::InvalidArgument, "unknown setting '" + key + "'");
    checkSetting(*s, value);
    s->set(result, value);
  }
  settings = result;
}

}  // namespace

SettingsPatch capture(const ChannelSettings& settings, const std::vector<std::string_view>& keys) {
  return captureWith(channelSettingsSchema(), settings, keys);
}

SettingsPatch capture(const ViewSettings& settings, const std::vector<std::string_view>& keys) {
  return captureWith(viewSettingsSchema(), settings, keys);
}

void apply(const SettingsPatch& patch, ChannelSettings& settings) {
  applyWith(channelSettingsSchema(), patch, settings);
}

void apply(const SettingsPatch& patch, ViewSettings& settings) {
  applyWith(viewSettingsSchema(), patch, settings);
}

SettingsPatch capture(const MeshSettings& settings, const std::vector<std::string_view>& keys) {
  return captureWith(meshSettingsSchema(), settings, keys);
}

void apply(const SettingsPatch& patch, MeshSettings& settings) {
  applyWith(meshSettingsSchema(), patch, settings);
}

const std::vector<std::string_view>& dataDependentChannelKeys() {
  static const std::vector<std::string_view> keys = {"visible",   "color", "range_min",
                                                     "range_max", "cull",  "cull_region"};
  return keys;
}

std::vector<std::string_view> channelLookKeys() {
  std::vector<std::string_view> keys;
  const auto& data = dataDependentChannelKeys();
  for (const auto& s : channelSettingsSchema()) {
    if (std::find(data.begin(), data.end(), s.key) == data.end())
      keys.push_back(s.key);
  }
  return keys;
}

double typeFullRange(VoxelType type) {
  switch (type) {
    case VoxelType::UInt8:
      return 255.0;
    case VoxelType::UInt16:
      return 65535.0;
    case VoxelType::Float32:
      return 1.0;
  }
  return 1.0;
}

void applyPreset(const ChannelPreset& preset, ChannelSettings& target, VoxelType targetType,
                 PresetRange range) {
  const float keepMin = target.rangeMin, keepMax = target.rangeMax;
  apply(preset.settings, target);
  switch (range) {
    case PresetRange::Keep:
      break;
    case PresetRange::ScaleToType: {
      const double scale = typeFullRange(targetType) / typeFullRange(preset.sourceType);
      target.rangeMin = static_cast<float>(target.rangeMin * scale);
      target.rangeMax = static_cast<float>(target.rangeMax * scale);
      break;
    }
    case PresetRange::KeepTarget:
      target.rangeMin = keepMin;
      target.rangeMax = keepMax;
      break;
  }
}

const std::vector<RegionLook>& regionLooks(const ProjectDataset& dataset, std::size_t c) {
  static const std::vector<RegionLook> none;
  return c < dataset.regionLooks.size() ? dataset.regionLooks[c] : none;
}

std::vector<RegionLook>& regionLooks(ProjectDataset& dataset, std::size_t c) {
  if (dataset.regionLooks.size() <= c)
    dataset.regionLooks.resize(std::max(c + 1, dataset.channels.size()));
  return dataset.regionLooks[c];
}

void setRegionLook(ProjectDataset& dataset, std::size_t c, std::size_t region,
                   const std::string& key, const SettingValue& value) {
  std::vector<RegionLook>& looks = regionLooks(dataset, c);
  auto look = std::find_if(looks.begin(), looks.end(),
                           [region](const RegionLook& l) { return l.region == region; });
  if (look == looks.end()) {
    looks.push_back({region, {}});
    look = std::prev(looks.end());
  }
  for (auto& [k, v] : look->settings.values) {
    if (k == key) {
      v = value;
      return;
    }
  }
  look->settings.values.emplace_back(key, value);
}

ChannelSettings regionSettings(const ProjectDataset& dataset, std::size_t c, std::size_t region) {
  ChannelSettings s = dataset.channels.at(c);
  for (const RegionLook& look : regionLooks(dataset, c)) {
    if (look.region == region)
      apply(look.settings, s);
  }
  return s;
}

}  // namespace fluxel

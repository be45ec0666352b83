#pragma once

#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include <glm/vec3.hpp>

#include "core/RenderSettings.h"

namespace fluxel {

// One description of every setting: its key, type, range, default and what it
// does. The project file, the CLI's --set keys, the GUI panels and the docs
// are all derived from these tables, so a setting is declared exactly once.
enum class SettingType { Float, Bool, Color, Vector, Choice, IndexList };

using SettingValue = std::variant<double, bool, glm::vec3, std::string, std::vector<std::size_t>>;

// A partial set of settings, key by key from the schema: a channel preset,
// the user's defaults or a movie's keyframe. Applying it changes only the
// keys it holds.
struct SettingsPatch {
  std::vector<std::pair<std::string, SettingValue>> values;
  bool empty() const { return values.empty(); }
};

template <typename Owner>
struct Setting {
  std::string_view key;
  SettingType type;
  std::string_view doc;
  double min = 0.0, max = 0.0;                 // Float, each component of Color/Vector
  std::vector<std::string_view> choices = {};  // Choice
  std::function<SettingValue(const Owner&)> get;
  std::function<void(Owner&, const SettingValue&)> set;
  bool wholeNumber = false;  // Float only: a count, accepted only whole
};

const std::vector<Setting<ChannelSettings>>& channelSettingsSchema();
const std::vector<Setting<ViewSettings>>& viewSettingsSchema();
const std::vector<Setting<MeshSettings>>& meshSettingsSchema();

// Text form of a value, as written on the command line and in the docs:
// "0.5", "true", "1,0.5,0", "layered", "2,0,1".
std::string formatSetting(const SettingValue& value);

// Parses text for a setting and checks type and range; throws
// Error(InvalidArgument) naming the key and the accepted values.
template <typename Owner>
SettingValue parseSetting(const Setting<Owner>& setting, std::string_view text);

// Validates a value (type, range, choice) for a setting; throws like parse.
template <typename Owner>
void checkSetting(const Setting<Owner>& setting, const SettingValue& value);

// Finds a setting by key; nullptr when there is none.
template <typename Owner>
const Setting<Owner>* findSetting(const std::vector<Setting<Owner>>& schema, std::string_view key);

}  // namespace fluxel

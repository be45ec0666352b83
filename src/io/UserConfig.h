#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/Project.h"

namespace fluxel {

// Per-user settings in the platform's usual place: $XDG_CONFIG_HOME/fluxel,
// or ~/.config/fluxel. (The GUI mirrors these in QSettings.)
std::filesystem::path userConfigDir();

// The settings new datasets and views start from, on top of what the data
// suggest (auto levels, channel colours): only the keys saved here apply.
struct UserDefaults {
  SettingsPatch channel;
  SettingsPatch view;
};

// Empty defaults when there is no file; Error naming the file when it is
// unreadable or holds an unknown setting.
UserDefaults readUserDefaults(const std::filesystem::path& dir = userConfigDir());
void writeUserDefaults(const UserDefaults& defaults,
                       const std::filesystem::path& dir = userConfigDir());

// The defaults file, and its document both ways, for a front end that
// reads and writes the same file its own way (the viewer, via QSettings).
std::filesystem::path userDefaultsFile(const std::filesystem::path& dir = userConfigDir());
nlohmann::ordered_json userDefaultsToJson(const UserDefaults& defaults);
// Error naming `file` for an unknown or invalid setting.
UserDefaults userDefaultsFromJson(const nlohmann::ordered_json& doc,
                                  const std::filesystem::path& file);

// Channel presets, one JSON file each in <dir>/presets, named by the preset.
void writeChannelPreset(const ChannelPreset& preset,
                        const std::filesystem::path& dir = userConfigDir());
ChannelPreset readChannelPreset(const std::string& name,
                                const std::filesystem::path& dir = userConfigDir());
std::vector<std::string> listChannelPresets(const std::filesystem::path& dir = userConfigDir());

// A preset file at an explicit path.
ChannelPreset readChannelPresetFile(const std::filesystem::path& file);
void writeChannelPresetFile(const ChannelPreset& preset, const std::filesystem::path& file);

}  // namespace fluxel

#include "io/UserConfig.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/Error.h"
#include "io/AtomicFile.h"
#include "io/JsonText.h"
#include "io/SettingsJson.h"

namespace fluxel {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace {

constexpr std::size_t kMaxConfigBytes = std::size_t{4} << 20;

json readJsonFile(const fs::path& file) {
  return parseJsonText<json>(readTextFile(file, kMaxConfigBytes, "settings file"), file);
}

void writeJsonFile(const json& doc, const fs::path& file) {
  std::error_code ec;
  fs::create_directories(file.parent_path(), ec);
  if (ec)
    throw Error(ErrorCode::WriteFailed, file, "cannot create its folder: " + ec.message());
  writeTextFileAtomically(file, doc.dump(2) + "\n");
}

// A preset name becomes a file name: letters, digits, space, '-', '_', '.'.
void checkPresetName(const std::string& name) {
  const bool ok = !name.empty() && name.size() <= 100 && name.front() != '.' &&
                  std::all_of(name.begin(), name.end(), [](char c) {
                    return std::isalnum(static_cast<unsigned char>(c)) || c == ' ' || c == '-' ||
                           c == '_' || c == '.';
                  });
  if (!ok) {
    throw Error(ErrorCode::InvalidArgument,
                "preset name '" + name + "': use letters, digits, spaces, '-', '_' or '.'");
  }
}

const char* typeName(VoxelType type) {
  return type == VoxelType::UInt8 ? "uint8" : type == VoxelType::UInt16 ? "uint16" : "float32";
}

}  // namespace

fs::path userConfigDir() {
  if (const char* xdg = std::getenv("XDG_CONFIG_HOME"); xdg && *xdg && fs::path(xdg).is_absolute())
    return fs::path(xdg) / "fluxel";
  if (const char* home = std::getenv("HOME"); home && *home)
    return fs::path(home) / ".config" / "fluxel";
  return fs::current_path() / ".fluxel";
}

fs::path userDefaultsFile(const fs::path& dir) {
  return dir / "defaults.json";
}

UserDefaults userDefaultsFromJson(const json& doc, const fs::path& file) {
  UserDefaults d;
  try {
    if (!doc.is_object())
      throw Error(ErrorCode::InvalidArgument, "expected an object");
    if (doc.contains("channel"))
      d.channel = settingsjson::patchFromJson(channelSettingsSchema(), doc["channel"], "channel");
    if (doc.contains("view"))
      d.view = settingsjson::patchFromJson(viewSettingsSchema(), doc["view"], "view");
  } catch (const Error& e) {
    throw Error(ErrorCode::Inconsistent, file, e.what());
  }
  return d;
}

json userDefaultsToJson(const UserDefaults& d) {
  return {{"format", "fluxel-defaults"},
          {"version", 1},
          {"channel", settingsjson::patchToJson(d.channel)},
          {"view", settingsjson::patchToJson(d.view)}};
}

UserDefaults readUserDefaults(const fs::path& dir) {
  const fs::path file = userDefaultsFile(dir);
  std::error_code ec;
  if (!fs::exists(file, ec))
    return {};
  return userDefaultsFromJson(readJsonFile(file), file);
}

void writeUserDefaults(const UserDefaults& d, const fs::path& dir) {
  writeJsonFile(userDefaultsToJson(d), userDefaultsFile(dir));
}

ChannelPreset readChannelPresetFile(const fs::path& file) {
  const json doc = readJsonFile(file);
  ChannelPreset p;
  try {
    if (!doc.is_object() || doc.value("format", "") != "fluxel-preset")
      throw Error(ErrorCode::InvalidArgument, "not a fluxel channel preset");
    p.name = doc.value("name", file.stem().string());
    const std::string type = doc.value("source_type", "uint8");
    p.sourceType = type == "uint16"    ? VoxelType::UInt16
                   : type == "float32" ? VoxelType::Float32
                                       : VoxelType::UInt8;
    if (!doc.contains("settings"))
      throw Error(ErrorCode::InvalidArgument, "'settings' is missing");
    p.settings = settingsjson::patchFromJson(channelSettingsSchema(), doc["settings"], "settings");
  } catch (const Error& e) {
    throw Error(ErrorCode::Inconsistent, file, e.what());
  } catch (const json::exception& e) {
    // A member of the wrong kind ("name": 3).
    throw Error(ErrorCode::Inconsistent, file,
                std::string("holds a member of the wrong kind: ") + e.what());
  }
  return p;
}

void writeChannelPresetFile(const ChannelPreset& p, const fs::path& file) {
  writeJsonFile({{"format", "fluxel-preset"},
                 {"version", 1},
                 {"name", p.name},
                 {"source_type", typeName(p.sourceType)},
                 {"settings", settingsjson::patchToJson(p.settings)}},
                file);
}

void writeChannelPreset(const ChannelPreset& preset, const fs::path& dir) {
  checkPresetName(preset.name);
  writeChannelPresetFile(preset, dir / "presets" / (preset.name + ".json"));
}

ChannelPreset readChannelPreset(const std::string& name, const fs::path& dir) {
  checkPresetName(name);
  return readChannelPresetFile(dir / "presets" / (name + ".json"));
}

std::vector<std::string> listChannelPresets(const fs::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir / "presets", ec)) {
    if (entry.path().extension() == ".json")
      names.push_back(entry.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace fluxel

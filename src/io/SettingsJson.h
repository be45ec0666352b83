#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/Error.h"
#include "core/Project.h"
#include "core/SettingsSchema.h"

namespace fluxel::settingsjson {

// Settings as JSON, key by key from the schema: numbers, booleans, [r, g, b]
// arrays, names and index arrays. Used by projects, presets and defaults.
nlohmann::ordered_json toJson(const SettingValue& value);

// Reads a value for `setting`; throws Error(InvalidArgument) saying what
// was expected (callers add the file and the place in it).
template <typename Owner>
SettingValue fromJson(const Setting<Owner>& setting, const nlohmann::ordered_json& value);

// Every schema key of `settings` into `object` (other keys left as they are).
template <typename Owner>
void writeSettings(const std::vector<Setting<Owner>>& schema, const Owner& settings,
                   nlohmann::ordered_json& object);

// The schema keys found in `object` into `settings`; every other key is
// returned, untouched, for the caller to keep or reject. `where` prefixes
// error messages, e.g. "datasets[0].channels[2]".
template <typename Owner>
nlohmann::ordered_json readSettings(const std::vector<Setting<Owner>>& schema,
                                    const nlohmann::ordered_json& object, Owner& settings,
                                    const std::string& where);

nlohmann::ordered_json patchToJson(const SettingsPatch& patch);
template <typename Owner>
SettingsPatch patchFromJson(const std::vector<Setting<Owner>>& schema,
                            const nlohmann::ordered_json& object, const std::string& where);

}  // namespace fluxel::settingsjson

#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "core/Error.h"

namespace fluxel {

// Text parsed as JSON (a project, a movie spec, a preset, Zarr metadata):
// whatever the parser refuses, broken syntax or a number beyond a double
// ("1e309"), is an Error(Corrupt) naming the file.
template <typename Json = nlohmann::ordered_json>
Json parseJsonText(std::string_view text, const std::filesystem::path& file) {
  try {
    return Json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw Error(ErrorCode::Corrupt, file, std::string("not valid JSON: ") + e.what());
  }
}

}  // namespace fluxel

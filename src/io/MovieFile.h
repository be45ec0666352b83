#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "core/Movie.h"

namespace fluxel {

// A movie spec as JSON (docs/movies.md), in its own file (.json) and under
// "movie" in a project:
//
//   { "format": "fluxel-movie", "version": 1, "fps": 30, "seconds": 6,
//     "width": 1024, "height": 1024,
//     "orbit": { "axis": "y", "frame": "screen", "degrees": 360, "timing": "linear" },
//     "time": { "first": 0, "last": 119, "per_second": 0 },
//     "keys": [ { "time": 0, "easing": "ease-in-out",
//                 "view": { <view keys> }, "channels": { "0": { <channel keys> } },
//                 "meshes": { "0": { <mesh keys> } } } ],
//     "encoding": { "quality": 18, "bitrate_kbps": 0 } }
//
// Every member but "format" and "version" is optional. Users write specs by
// hand, so an unknown member is an error, not kept.
constexpr int kMovieFormatVersion = 1;

nlohmann::ordered_json movieToJson(const MovieSpec& spec);
// `where` starts every error message: the file, and the place in it
// ("movie.json", "p.fluxel: movie"). Throws Error(InvalidArgument) naming
// the member and its place, e.g. "movie.json: keys[1].channels.0.alpha:
// 1.5 is out of range [0, 1]"; the spec comes back normalized (keys sorted).
MovieSpec movieFromJson(const nlohmann::ordered_json& json, const std::string& where);

// Reads and writes a movie file; writing is atomic.
MovieSpec readMovieFile(const std::filesystem::path& file);
void writeMovieFile(const MovieSpec& spec, const std::filesystem::path& file);

}  // namespace fluxel

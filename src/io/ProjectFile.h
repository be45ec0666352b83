#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "core/Project.h"

namespace fluxel {

// The project file (.fluxel): JSON with a format name and version. Every
// setting is written by its schema key (core/SettingsSchema.h), so a new
// setting needs no code here. Reading migrates older versions step by
// step; keys this version does not know are kept and written back.
//
//   { "format": "fluxel-project", "version": 1,
//     "datasets": [ { "name", "paths": [ { "relative", "absolute" } ],
//                     "files_are_channels", "spacing", "unit", "frame",
//                     "placement": { "offset": [x, y, z], "rotation": [x, y, z] },
//                     "channels": [ { <channel keys> } ] } ],
//     "views": [ { "datasets": [0], "synchronized", <view keys> } ],
//     "layout": "1" | "2" | "4", "sync": { "rotation", "zoom", "pan" } }
constexpr int kProjectFormatVersion = 4;

// A data file the project names that is not where it was.
struct MissingData {
  std::size_t dataset = 0;
  std::string path;                // as stored (absolute)
  std::vector<std::string> tried;  // every place looked at
};

struct OpenedProject {
  Project project;
  std::vector<MissingData> missing;  // the project opens anyway
  std::vector<std::string> notes;    // e.g. written by a newer version
};

// Reads and migrates a project; data paths are resolved relative to the
// project file first, then as stored absolutely, then beside the project
// by file name. Throws Error naming the file for anything it cannot read
// as a project; a missing data file is reported, not thrown.
OpenedProject readProject(const std::filesystem::path& file);
OpenedProject parseProject(const std::string& text, const std::filesystem::path& file);

// The JSON text of a project saved as `file` (paths made relative to it).
std::string formatProject(const Project& project, const std::filesystem::path& file);
// Saves atomically: the previous file survives any failure.
void writeProject(const Project& project, const std::filesystem::path& file);

// Points a dataset at files in a new place (after a MissingData report).
void relocateDataset(Project& project, std::size_t dataset, std::vector<std::string> paths);

}  // namespace fluxel

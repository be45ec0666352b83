#pragma once

#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "render/FrameRequest.h"
#include "scene/ProjectScene.h"

namespace fluxel::cli {

// What `render`, `bench render` and `apply` share: which data or project,
// and how to draw it.
struct SceneOptions {
  std::vector<std::string> inputs;
  bool filesAreChannels = false;
  std::string spacing;
  std::string mode;        // layered | depth | composite
  std::string projection;  // perspective | ortho
  std::string view;        // +x ... -z
  bool mip = false;
  bool scaleBar = false, axes = false, boundingBox = false;  // overlays
  std::string background;
  std::vector<std::string> meshes;   // mesh files shown with the data
  std::vector<std::string> shapes;   // "KIND [centre=X,Y,Z] [size=X,Y,Z] [rotate=X,Y,Z]"
  std::vector<std::string> regions;  // "mesh:N", "FILE", "FILE:V,V,…", "FILE:any"
  std::vector<std::string> sets;     // KEY=VALUE, from the settings schema
  std::vector<std::string> presets;  // NAME or NAME@CHANNEL
  std::string presetRange = "scale";
  bool noUserDefaults = false;
  std::string frameMemory;                   // "512M": what a streamed time series may keep
  std::optional<std::size_t> series, level;  // of a file holding several images, a pyramid
  bool salvage = false;                      // open what is readable of truncated files
  std::size_t width = 1024, height = 1024;
};

void addSceneOptions(CLI::App& cmd, SceneOptions& options);

// --renderer auto|gl|cpu|reference (see render/RenderEngine.h), into `choice`.
void addRendererOption(CLI::App& cmd, std::string& choice);

bool isProjectFile(const std::string& path);

// Channel N counted across the scene's datasets: (dataset, channel); throws
// Error(InvalidArgument) beginning with `what` when there is no such channel.
std::pair<std::size_t, std::size_t> channelAt(const ProjectScene& scene, std::size_t n,
                                              const std::string& what);

// A project (one .fluxel input) or data (files, folders, patterns) as a
// scene: data start from their own defaults and the user's, then the named
// options, presets and every --set apply in order, to every view and channel.
// Missing data of a project are reported on stderr.
ProjectScene buildScene(const SceneOptions& options);

// One frame request for the scene's first view.
FrameRequest frameRequest(const ProjectScene& scene, std::size_t width, std::size_t height);

// Applies "key=value": view keys to every view, channel keys to every
// channel, "channel.N.key" to channel N (counted across the datasets in
// order), "mesh.key" to every mesh and "mesh.N.key" to mesh N; throws
// Error(InvalidArgument) otherwise.
void applySet(ProjectScene& scene, const std::string& assignment);

// The user's defaults, unless the options turn them off.
UserDefaults userDefaults(const SceneOptions& options);

PresetRange parsePresetRange(const std::string& text);

// Adds the regions of a --region description to every dataset: mesh:N (the
// inside of mesh N), a label volume (one region per label value it holds),
// FILE:V,V,… (those values) or FILE:any (every voxel that is not 0).
void addRegions(ProjectScene& scene, const std::string& description);

// Adds the shape of a --shape description to every view of the scene.
void addShape(ProjectScene& scene, const std::string& description);

}  // namespace fluxel::cli

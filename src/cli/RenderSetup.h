#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "core/Dataset.h"
#include "core/RenderSettings.h"
#include "render/FrameRequest.h"

namespace fluxel::cli {

// What `render` and `bench render` share: which data, and how to draw it.
struct SceneOptions {
  std::vector<std::string> inputs;
  bool filesAreChannels = false;
  std::string spacing;
  std::string mode;        // layered | depth | composite
  std::string projection;  // perspective | ortho
  std::string view;        // +x ... -z
  bool mip = false;
  std::string background;
  std::vector<std::string> sets;  // KEY=VALUE, from the settings schema
  std::size_t width = 1024, height = 1024;
};

void addSceneOptions(CLI::App& cmd, SceneOptions& options);

struct Scene {
  Dataset dataset;
  std::vector<ChannelSettings> channels;
  ViewSettings view;
};

// Loads the inputs and builds the settings: defaults from the data, then the
// named options, then every --set in order.
Scene buildScene(const SceneOptions& options);

// One frame request for the scene's first time point.
FrameRequest frameRequest(const Scene& scene, std::size_t width, std::size_t height);

// Applies "key=value" (view keys, channel keys for all channels, or
// "channel.N.key" for channel N); throws Error(InvalidArgument) otherwise.
void applySet(Scene& scene, const std::string& assignment);

}  // namespace fluxel::cli

#include "cli/RenderSetup.h"

#include "cli/Commands.h"

#include <charconv>
#include <string>

#include "core/Error.h"
#include "core/SettingsSchema.h"
#include "io/ReaderRegistry.h"
#include "render/DefaultSettings.h"
#include "render/RayGeometry.h"

namespace fluxel::cli {

void addSceneOptions(CLI::App& cmd, SceneOptions& o) {
  cmd.add_option("inputs", o.inputs, "Volume files, plane folders or patterns")->required();
  cmd.add_flag("--files-are-channels", o.filesAreChannels,
               "Combine all inputs as the channels of one dataset");
  cmd.add_option("--spacing", o.spacing, "Override the voxel size: X,Y,Z");
  cmd.add_option("--width", o.width, "Image width in pixels")
      ->check(CLI::Range(1, 16384))
      ->capture_default_str();
  cmd.add_option("--height", o.height, "Image height in pixels")
      ->check(CLI::Range(1, 16384))
      ->capture_default_str();
  cmd.add_option("--mode", o.mode, "Multi-channel mode")
      ->check(CLI::IsMember({"layered", "depth", "composite"}));
  cmd.add_option("--projection", o.projection, "Camera projection")
      ->check(CLI::IsMember({"perspective", "ortho"}));
  cmd.add_option("--view", o.view, "Look along an axis")
      ->check(CLI::IsMember({"+x", "-x", "+y", "-y", "+z", "-z"}));
  cmd.add_flag("--mip", o.mip, "Maximum intensity projection for every channel");
  cmd.add_option("--background", o.background, "Background colour R,G,B in 0..1");
  cmd.add_option("--set", o.sets,
                 "KEY=VALUE: any rendering setting (see `fluxel settings`); channel keys apply "
                 "to every channel, or to one as channel.N.KEY");
}

void applySet(Scene& scene, const std::string& assignment) {
  const std::size_t eq = assignment.find('=');
  if (eq == std::string::npos) {
    throw Error(ErrorCode::InvalidArgument, "--set needs KEY=VALUE, got '" + assignment + "'");
  }
  std::string key = assignment.substr(0, eq);
  const std::string value = assignment.substr(eq + 1);
  if (const auto* s = findSetting(viewSettingsSchema(), key)) {
    s->set(scene.view, parseSetting(*s, value));
    return;
  }
  // channel.N.key or key for all channels.
  std::size_t first = 0, last = scene.channels.size();
  if (key.rfind("channel.", 0) == 0) {
    const std::size_t dot = key.find('.', 8);
    std::size_t index = 0;
    const auto [ptr, ec] = std::from_chars(
        key.data() + 8, key.data() + (dot == std::string::npos ? key.size() : dot), index);
    if (ec != std::errc() || dot == std::string::npos || index >= scene.channels.size()) {
      throw Error(ErrorCode::InvalidArgument, "--set " + key + ": no such channel (the data has " +
                                                  std::to_string(scene.channels.size()) +
                                                  ", counted from 0)");
    }
    first = index;
    last = index + 1;
    key = key.substr(dot + 1);
  }
  const auto* s = findSetting(channelSettingsSchema(), key);
  if (!s) {
    throw Error(ErrorCode::InvalidArgument,
                "--set: unknown setting '" + key + "' (`fluxel settings` lists them)");
  }
  const SettingValue parsed = parseSetting(*s, value);
  for (std::size_t c = first; c < last; ++c)
    s->set(scene.channels[c], parsed);
}

Scene buildScene(const SceneOptions& o) {
  ReadOptions read;
  if (!o.spacing.empty()) {
    const auto s = parseTriple(o.spacing, "--spacing");
    read.spacing = glm::dvec3(s[0], s[1], s[2]);
  }
  Scene scene;
  if (o.filesAreChannels || o.inputs.size() == 1) {
    scene.dataset = openChannels({o.inputs.begin(), o.inputs.end()}, read);
  } else {
    throw Error(ErrorCode::InvalidArgument,
                "several inputs: add --files-are-channels to combine them as channels");
  }
  scene.channels = defaultChannelSettings(scene.dataset);
  if (!o.mode.empty())
    applySet(scene, "mode=" + o.mode);
  if (!o.projection.empty())
    applySet(scene, "camera.projection=" + o.projection);
  if (!o.view.empty())
    viewPresetRotation(o.view.c_str(), scene.view.camera.rotation);
  if (o.mip)
    applySet(scene, "mip=true");
  if (!o.background.empty())
    applySet(scene, "background=" + o.background);
  for (const std::string& s : o.sets)
    applySet(scene, s);
  return scene;
}

FrameRequest frameRequest(const Scene& scene, std::size_t width, std::size_t height) {
  FrameRequest r;
  r.width = width;
  r.height = height;
  r.view = scene.view;
  for (std::size_t c = 0; c < scene.channels.size(); ++c) {
    r.channels.push_back({&scene.dataset.volume(c, 0), scene.channels[c]});
  }
  return r;
}

}  // namespace fluxel::cli

#include "cli/RenderSetup.h"

#include <charconv>
#include <cstdio>
#include <filesystem>
#include <string>

#include "cli/Commands.h"
#include "core/Error.h"
#include "core/SettingsSchema.h"
#include "io/ProjectFile.h"
#include "render/RayGeometry.h"

namespace fluxel::cli {

void addSceneOptions(CLI::App& cmd, SceneOptions& o) {
  cmd.add_option("inputs", o.inputs,
                 "Volume files, plane folders or patterns, or one project (.fluxel)")
      ->required();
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
  cmd.add_flag("--scale-bar", o.scaleBar, "Draw a scale bar (the data's unit, from the spacing)");
  cmd.add_flag("--axes", o.axes, "Draw orientation axes (x, y, z in red, green, blue)");
  cmd.add_flag("--bounding-box", o.boundingBox, "Draw the volume's bounding box");
  cmd.add_option("--preset", o.presets,
                 "Apply a saved channel preset (see `fluxel preset`): NAME for every channel, "
                 "NAME@N for channel N");
  cmd.add_option("--preset-range", o.presetRange,
                 "A preset's display range on other data: keep, scale (by the voxel types' "
                 "ranges) or target (the channel's own auto levels)")
      ->check(CLI::IsMember({"keep", "scale", "target"}))
      ->capture_default_str();
  cmd.add_option("--set", o.sets,
                 "KEY=VALUE: any rendering setting (see `fluxel settings`); channel keys apply "
                 "to every channel, or to one as channel.N.KEY");
  cmd.add_flag("--no-user-defaults", o.noUserDefaults,
               "Ignore the settings saved with `fluxel defaults`");
}

// Channel N counted across the datasets: (dataset, channel).
std::pair<std::size_t, std::size_t> channelAt(const ProjectScene& scene, std::size_t n,
                                              const std::string& what) {
  std::size_t total = 0;
  for (std::size_t d = 0; d < scene.project.datasets.size(); ++d) {
    const std::size_t count = scene.project.datasets[d].channels.size();
    if (n < total + count)
      return {d, n - total};
    total += count;
  }
  throw Error(ErrorCode::InvalidArgument,
              what + ": no such channel (there are " + std::to_string(total) + ", counted from 0)");
}

void addRendererOption(CLI::App& cmd, std::string& choice) {
  cmd.add_option("--renderer", choice,
                 "auto: gl on a GPU, cpu on a software rasterizer or without GL; gl: the "
                 "OpenGL ray caster; cpu: the CPU ray caster; reference: the reference "
                 "renderer (slow)")
      ->check(CLI::IsMember({"auto", "gl", "cpu", "reference"}))
      ->capture_default_str();
}

bool isProjectFile(const std::string& path) {
  return std::filesystem::path(path).extension() == ".fluxel";
}

namespace {

template <typename Fn>
void forChannels(ProjectScene& scene, std::optional<std::size_t> only, const std::string& what,
                 Fn fn) {
  if (only) {
    const auto [d, c] = channelAt(scene, *only, what);
    fn(scene, d, c);
    return;
  }
  for (std::size_t d = 0; d < scene.project.datasets.size(); ++d) {
    for (std::size_t c = 0; c < scene.project.datasets[d].channels.size(); ++c)
      fn(scene, d, c);
  }
}

VoxelType dataType(const ProjectScene& scene, std::size_t dataset) {
  const SceneDataset& loaded = scene.datasets.at(dataset);
  return loaded.data ? loaded.data->type() : VoxelType::UInt8;
}

}  // namespace

void applySet(ProjectScene& scene, const std::string& assignment) {
  const std::size_t eq = assignment.find('=');
  if (eq == std::string::npos) {
    throw Error(ErrorCode::InvalidArgument, "--set needs KEY=VALUE, got '" + assignment + "'");
  }
  std::string key = assignment.substr(0, eq);
  const std::string value = assignment.substr(eq + 1);
  if (const auto* s = findSetting(viewSettingsSchema(), key)) {
    const SettingValue parsed = parseSetting(*s, value);
    for (ProjectView& v : scene.project.views)
      s->set(v.settings, parsed);
    return;
  }
  std::optional<std::size_t> only;
  if (key.rfind("channel.", 0) == 0) {
    const std::size_t dot = key.find('.', 8);
    std::size_t index = 0;
    const auto [ptr, ec] = std::from_chars(
        key.data() + 8, key.data() + (dot == std::string::npos ? key.size() : dot), index);
    if (ec != std::errc() || dot == std::string::npos) {
      throw Error(ErrorCode::InvalidArgument, "--set " + key + ": expected channel.N.KEY");
    }
    only = index;
    key = key.substr(dot + 1);
  }
  const auto* s = findSetting(channelSettingsSchema(), key);
  if (!s) {
    throw Error(ErrorCode::InvalidArgument,
                "--set: unknown setting '" + key + "' (`fluxel settings` lists them)");
  }
  const SettingValue parsed = parseSetting(*s, value);
  forChannels(scene, only, "--set " + assignment,
              [&](ProjectScene& sc, std::size_t d, std::size_t c) {
                s->set(sc.project.datasets[d].channels[c], parsed);
              });
}

PresetRange parsePresetRange(const std::string& text) {
  if (text == "keep")
    return PresetRange::Keep;
  if (text == "target")
    return PresetRange::KeepTarget;
  return PresetRange::ScaleToType;
}

UserDefaults userDefaults(const SceneOptions& o) {
  return o.noUserDefaults ? UserDefaults{} : readUserDefaults();
}

ProjectScene buildScene(const SceneOptions& o) {
  const UserDefaults defaults = userDefaults(o);
  ProjectScene scene;
  if (o.inputs.size() == 1 && isProjectFile(o.inputs[0])) {
    if (o.filesAreChannels || !o.spacing.empty()) {
      throw Error(ErrorCode::InvalidArgument, o.inputs[0],
                  "--files-are-channels and --spacing describe data, not a project");
    }
    OpenedProject opened = readProject(o.inputs[0]);
    for (const std::string& note : opened.notes)
      std::fprintf(stderr, "%s: %s\n", o.inputs[0].c_str(), note.c_str());
    for (const MissingData& m : opened.missing) {
      std::fprintf(stderr, "%s: data file missing: %s (looked at:", o.inputs[0].c_str(),
                   m.path.c_str());
      for (const std::string& t : m.tried)
        std::fprintf(stderr, " %s", t.c_str());
      std::fprintf(stderr, ")\n");
    }
    scene = loadScene(std::move(opened.project), defaults);
  } else {
    if (o.inputs.size() > 1 && !o.filesAreChannels) {
      throw Error(ErrorCode::InvalidArgument,
                  "several inputs: add --files-are-channels to combine them as channels");
    }
    for (const std::string& input : o.inputs) {
      if (isProjectFile(input))
        throw Error(ErrorCode::InvalidArgument, input, "a project is rendered on its own");
    }
    DataSource source;
    source.paths = o.inputs;
    source.filesAreChannels = o.filesAreChannels;
    if (!o.spacing.empty()) {
      const auto s = parseTriple(o.spacing, "--spacing");
      source.spacing = glm::dvec3(s[0], s[1], s[2]);
    }
    addDataset(scene, source, defaults);
  }
  if (!o.mode.empty())
    applySet(scene, "mode=" + o.mode);
  if (!o.projection.empty())
    applySet(scene, "camera.projection=" + o.projection);
  if (!o.view.empty()) {
    for (ProjectView& v : scene.project.views)
      viewPresetRotation(o.view.c_str(), v.settings.camera.rotation);
  }
  if (o.mip)
    applySet(scene, "mip=true");
  if (!o.background.empty())
    applySet(scene, "background=" + o.background);
  if (o.scaleBar)
    applySet(scene, "scale_bar=true");
  if (o.axes)
    applySet(scene, "axes=true");
  if (o.boundingBox)
    applySet(scene, "bounding_box=true");
  for (const std::string& p : o.presets) {
    const std::size_t at = p.rfind('@');
    std::optional<std::size_t> only;
    if (at != std::string::npos) {
      std::size_t n = 0;
      const auto [ptr, ec] = std::from_chars(p.data() + at + 1, p.data() + p.size(), n);
      if (ec != std::errc() || ptr != p.data() + p.size())
        throw Error(ErrorCode::InvalidArgument, "--preset " + p + ": expected NAME@CHANNEL");
      only = n;
    }
    const ChannelPreset preset = readChannelPreset(p.substr(0, at));
    const PresetRange range = parsePresetRange(o.presetRange);
    forChannels(scene, only, "--preset " + p, [&](ProjectScene& sc, std::size_t d, std::size_t c) {
      applyPreset(preset, sc.project.datasets[d].channels[c], dataType(sc, d), range);
    });
  }
  for (const std::string& s : o.sets)
    applySet(scene, s);
  return scene;
}

FrameRequest frameRequest(const ProjectScene& scene, std::size_t width, std::size_t height) {
  return viewRequest(scene, 0, width, height);
}

}  // namespace fluxel::cli

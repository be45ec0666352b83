#include "cli/RenderSetup.h"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <string>

#include "cli/Commands.h"
#include "cli/Progress.h"
#include "core/Error.h"
#include "core/SettingsSchema.h"
#include "io/MemoryBudget.h"
#include "io/ProjectFile.h"
#include "io/ReaderRegistry.h"
#include "render/RayGeometry.h"

namespace fluxel::cli {

void addSceneOptions(CLI::App& cmd, SceneOptions& o) {
  cmd.add_option("inputs", o.inputs,
                 "Volume files, plane folders or patterns, or one project (.fluxel)")
      ->required();
  cmd.add_flag("--files-are-channels", o.filesAreChannels,
               "Combine all inputs as the channels of one dataset");
  cmd.add_option("--spacing", o.spacing, "Override the voxel size: X,Y,Z");
  cmd.add_option("--series,--scene", o.series,
                 "Which image of a file holding several (CZI scenes, LIF images, ND2 "
                 "positions, OME-Zarr series or wells), counted from 0; `fluxel info` lists "
                 "them (default: the first)");
  cmd.add_option("--level", o.level,
                 "Which resolution level of a pyramid (OME-Zarr), 0 the finest (default: the "
                 "coarsest with a voxel per pixel of the output, among those that fit in "
                 "memory)");
  cmd.add_flag("--salvage", o.salvage,
               "Open what is readable of a truncated file (TIFF, OME-TIFF, ImageJ, raw NRRD): the "
               "complete time points, or the complete z planes of the first; notes on stderr say "
               "what was left out");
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
  cmd.add_option("--mesh", o.meshes,
                 "A mesh to show with the data (OBJ, PLY, STL, glTF, Amira .surf), its "
                 "coordinates in µm of the data's frame; repeat for more");
  cmd.add_option("--shape", o.shapes,
                 "A shape to show: 'box|ellipsoid|cylinder [centre=X,Y,Z] [size=X,Y,Z] "
                 "[rotate=X,Y,Z]' (µm and degrees; by default at the data's centre, a quarter "
                 "of its size)");
  cmd.add_option("--region,--regions", o.regions,
                 "Regions of every dataset, numbered from 0 in the order given: mesh:N (inside "
                 "mesh N, placed by its transform), LABELS.tif|.nrrd (one region per label "
                 "value, same grid as the data), LABELS.tif:V,V,... (those values) or "
                 "LABELS.tif:any (every voxel that is not 0); for cull, cull_region and "
                 "channel.N.region.R.KEY");
  cmd.add_option("--frame-memory", o.frameMemory,
                 "Memory a time series may keep its time points in, e.g. 512M or 2G; the "
                 "others are read as they are shown (default: FLUXEL_FRAME_MEMORY, else a "
                 "quarter of the memory available)");
  addMemoryLimitOption(cmd);
  addGpuMemoryOption(cmd);
  cmd.add_option("--set", o.sets,
                 "KEY=VALUE: any rendering setting (see `fluxel settings`); channel keys apply "
                 "to every channel, or to one as channel.N.KEY, and inside region R as "
                 "region.R.KEY or channel.N.region.R.KEY; mesh keys as mesh.KEY (every mesh) or "
                 "mesh.N.KEY");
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

namespace {

// "PREFIX.N.KEY" to KEY and N; "PREFIX.KEY" to KEY where the index may be
// left out (every one). Throws Error(InvalidArgument) for another form.
std::optional<std::size_t> takeIndex(std::string& key, const std::string& prefix, bool required) {
  const std::string original = key;
  key = key.substr(prefix.size() + 1);
  const std::size_t dot = key.find('.');
  if (dot == std::string::npos && !required)
    return std::nullopt;
  std::size_t index = 0;
  const auto [ptr, ec] = std::from_chars(
      key.data(), key.data() + (dot == std::string::npos ? key.size() : dot), index);
  if (ec != std::errc() || dot == std::string::npos || ptr != key.data() + dot) {
    throw Error(ErrorCode::InvalidArgument,
                "--set " + original + ": expected " + prefix + ".N.KEY");
  }
  key = key.substr(dot + 1);
  return index;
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
  if (key.rfind("mesh.", 0) == 0) {
    only = takeIndex(key, "mesh", false);
    const auto* s = findSetting(meshSettingsSchema(), key);
    if (!s) {
      throw Error(ErrorCode::InvalidArgument,
                  "--set: unknown mesh setting '" + key + "' (`fluxel settings` lists them)");
    }
    const SettingValue parsed = parseSetting(*s, value);
    const std::size_t count = scene.project.meshes.size();
    if (only && *only >= count) {
      throw Error(ErrorCode::InvalidArgument, "--set " + assignment + ": there are " +
                                                  std::to_string(count) +
                                                  " meshes, numbered from 0");
    }
    for (std::size_t m = 0; m < count; ++m) {
      if (!only || *only == m)
        s->set(scene.project.meshes[m].settings, parsed);
    }
    return;
  }
  if (key.rfind("channel.", 0) == 0)
    only = takeIndex(key, "channel", true);
  if (key.rfind("region.", 0) == 0) {
    const std::size_t region = *takeIndex(key, "region", true);
    const auto* s = findSetting(channelSettingsSchema(), key);
    if (!s || !regionLookKeyAllowed(key)) {
      throw Error(ErrorCode::InvalidArgument,
                  "--set " + assignment + ": '" + key +
                      "' is not a channel setting a region can have (`fluxel settings` lists "
                      "them; culling is the channel's)");
    }
    const SettingValue parsed = parseSetting(*s, value);
    forChannels(scene, only, "--set " + assignment,
                [&](ProjectScene& sc, std::size_t d, std::size_t c) {
                  ProjectDataset& ds = sc.project.datasets[d];
                  if (region >= ds.regions.size()) {
                    throw Error(ErrorCode::InvalidArgument,
                                "--set " + assignment + ": dataset '" + ds.name + "' has " +
                                    std::to_string(ds.regions.size()) +
                                    " regions, numbered from 0 (add them with --region)");
                  }
                  setRegionLook(ds, c, region, std::string(s->key), parsed);
                });
    return;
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
  if (!o.frameMemory.empty()) {
    const auto bytes = parseByteSize(o.frameMemory);
    if (!bytes || *bytes == 0)
      throw Error(ErrorCode::InvalidArgument,
                  "--frame-memory " + o.frameMemory + ": give a size such as 512M or 2G");
    setDefaultFrameBudget(*bytes);
  }
  // A pyramid opens at the level with a voxel per pixel of the output.
  setDefaultDetailPixels(std::max(o.width, o.height));
  const UserDefaults defaults = userDefaults(o);
  ProjectScene scene;
  if (o.inputs.size() == 1 && isProjectFile(o.inputs[0])) {
    if (o.filesAreChannels || !o.spacing.empty() || o.series || o.level) {
      throw Error(ErrorCode::InvalidArgument, o.inputs[0],
                  "--files-are-channels, --spacing, --series and --level describe data, not a "
                  "project");
    }
    OpenedProject opened = readProject(o.inputs[0]);
    for (ProjectDataset& ds : opened.project.datasets)
      ds.source.salvage = o.salvage;
    for (const std::string& note : opened.notes)
      std::fprintf(stderr, "%s: %s\n", o.inputs[0].c_str(), note.c_str());
    for (const MissingData& m : opened.missing) {
      std::fprintf(stderr, "%s: data file missing: %s (looked at:", o.inputs[0].c_str(),
                   m.path.c_str());
      for (const std::string& t : m.tried)
        std::fprintf(stderr, " %s", t.c_str());
      std::fprintf(stderr, ")\n");
    }
    scene = loadProjectScene(std::move(opened.project), o.inputs[0], defaults);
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
    source.series = o.series;
    source.level = o.level;
    source.salvage = o.salvage;
    if (!o.spacing.empty()) {
      const auto s = parseTriple(o.spacing, "--spacing");
      source.spacing = glm::dvec3(s[0], s[1], s[2]);
    }
    addDataset(scene, source, defaults);
  }
  // What a reader left out (a salvaged file) is said, as the notes of a project are.
  for (const SceneDataset& loaded : scene.datasets) {
    if (loaded.data) {
      for (const std::string& note : loaded.data->notes())
        std::fprintf(stderr, "%s: %s\n", loaded.data->source().c_str(), note.c_str());
    }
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
  for (const std::string& path : o.meshes) {
    TerminalProgress bar("reading " + std::filesystem::path(path).filename().string());
    PreparedMeshes prepared = prepareMeshFile(path, bar.callback());
    for (const std::string& note : prepared.notes)
      std::fprintf(stderr, "%s: %s\n", path.c_str(), note.c_str());
    addPreparedMeshes(scene, std::move(prepared));
  }
  for (const std::string& shape : o.shapes)
    addShape(scene, shape);
  for (const std::string& r : o.regions)
    addRegions(scene, r);
  for (const std::string& s : o.sets)
    applySet(scene, s);
  return scene;
}

void addShape(ProjectScene& scene, const std::string& description) {
  std::vector<std::string> words;
  std::size_t start = 0;
  while (start < description.size()) {
    const std::size_t space = description.find(' ', start);
    const std::size_t end = space == std::string::npos ? description.size() : space;
    if (end > start)
      words.push_back(description.substr(start, end - start));
    start = end + 1;
  }
  const auto& names = shapeNames();
  const auto kind = words.empty() ? names.end() : std::find(names.begin(), names.end(), words[0]);
  if (kind == names.end()) {
    throw Error(ErrorCode::InvalidArgument,
                "--shape '" + description + "': expected box, ellipsoid or cylinder first");
  }
  // By default at the centre of the data, a quarter of its size.
  glm::vec3 centre(0.0f), size(10.0f), rotate(0.0f);
  if (!scene.project.views.empty()) {
    centre = viewDataCentre(scene, 0);
    for (std::size_t d : scene.project.views[0].datasets) {
      if (const auto& data = scene.datasets.at(d).data) {
        const glm::dvec3 s = data->spacing();
        const Extent e = data->extent();
        const float side = 0.25f * static_cast<float>(std::min({s.x * static_cast<double>(e.x),
                                                                s.y * static_cast<double>(e.y),
                                                                s.z * static_cast<double>(e.z)}));
        size = glm::vec3(side);
        break;
      }
    }
  }
  for (std::size_t i = 1; i < words.size(); ++i) {
    const std::size_t eq = words[i].find('=');
    const std::string key = words[i].substr(0, eq);
    glm::vec3* target = key == "centre" || key == "center" ? &centre
                        : key == "size"                    ? &size
                        : key == "rotate"                  ? &rotate
                                                           : nullptr;
    if (eq == std::string::npos || !target) {
      throw Error(ErrorCode::InvalidArgument, "--shape '" + description + "': '" + words[i] +
                                                  "' is not centre=X,Y,Z, size=X,Y,Z or "
                                                  "rotate=X,Y,Z");
    }
    const auto v = parseTriple(words[i].substr(eq + 1), "--shape " + key);
    *target =
        glm::vec3(static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2]));
  }
  if (!(size.x > 0 && size.y > 0 && size.z > 0))
    throw Error(ErrorCode::InvalidArgument, "--shape '" + description + "': size must be positive");
  PreparedMeshes prepared =
      prepareShape(static_cast<ShapeKind>(kind - names.begin()), size, centre);
  prepared.meshes[0].settings.rotate = rotate;
  addPreparedMeshes(scene, std::move(prepared));
}

void addRegions(ProjectScene& scene, const std::string& description) {
  std::vector<ProjectRegion> regions;
  if (description.rfind("mesh:", 0) == 0) {
    std::size_t m = 0;
    const char* begin = description.data() + 5;
    const char* end = description.data() + description.size();
    const auto [ptr, ec] = std::from_chars(begin, end, m);
    if (ec != std::errc() || ptr != end)
      throw Error(ErrorCode::InvalidArgument, "--region " + description + ": expected mesh:N");
    if (m >= scene.project.meshes.size()) {
      throw Error(ErrorCode::InvalidArgument,
                  "--region " + description + ": there are " +
                      std::to_string(scene.project.meshes.size()) +
                      " meshes, numbered from 0 (add them with --mesh or --shape)");
    }
    ProjectRegion r;
    r.source.mesh = m;
    regions.push_back(r);
  } else {
    // FILE, FILE:V,V,… or FILE:any; a colon is part of the path unless
    // what follows it is a list of values or "any".
    std::string path = description, values;
    const std::size_t colon = description.rfind(':');
    if (colon != std::string::npos) {
      const std::string tail = description.substr(colon + 1);
      if (tail == "any" ||
          (!tail.empty() && tail.find_first_not_of("0123456789,") == std::string::npos)) {
        path = description.substr(0, colon);
        values = tail;
      }
    }
    std::vector<std::uint32_t> chosen;
    bool any = values == "any";
    if (!any && !values.empty()) {
      std::size_t start = 0;
      while (start <= values.size()) {
        const std::size_t comma = std::min(values.find(',', start), values.size());
        std::uint32_t v = 0;
        const auto [ptr, ec] = std::from_chars(values.data() + start, values.data() + comma, v);
        if (ec != std::errc() || ptr != values.data() + comma || v < 1 || v > 65535)
          throw Error(ErrorCode::InvalidArgument,
                      "--region " + description + ": label values are whole numbers 1 to 65535");
        chosen.push_back(v);
        start = comma + 1;
      }
    }
    regions = labelRegions(path, chosen, any);
  }
  for (ProjectDataset& ds : scene.project.datasets)
    ds.regions.insert(ds.regions.end(), regions.begin(), regions.end());
}

FrameRequest frameRequest(const ProjectScene& scene, std::size_t width, std::size_t height) {
  return viewRequest(scene, 0, width, height);
}

}  // namespace fluxel::cli

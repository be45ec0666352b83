#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli/Commands.h"
#include "cli/RenderSetup.h"
#include "core/Error.h"
#include "core/SettingsSchema.h"
#include "io/ProjectFile.h"
#include "io/UserConfig.h"

namespace fluxel::cli {

namespace {

void printPatch(const SettingsPatch& patch, const char* prefix) {
  for (const auto& [key, value] : patch.values)
    std::printf("%s%s=%s\n", prefix, key.c_str(), formatSetting(value).c_str());
}

// Channel N of a project, counted across its datasets, with its data's type.
std::pair<ChannelSettings, VoxelType> projectChannel(const std::string& project, std::size_t n) {
  SceneOptions o;
  o.inputs = {project};
  o.noUserDefaults = true;
  const ProjectScene scene = buildScene(o);
  const auto [d, c] = channelAt(scene, n, project + ": --channel " + std::to_string(n));
  const auto& loaded = scene.datasets[d];
  return {scene.project.datasets[d].channels[c],
          loaded.data ? loaded.data->type() : VoxelType::UInt8};
}

struct PresetOptions {
  std::string name, project;
  std::size_t channel = 0;
  std::vector<std::string> sets;
};

}  // namespace

void addPresetCommands(CLI::App& app) {
  auto o = std::make_shared<PresetOptions>();

  CLI::App* preset = app.add_subcommand("preset", "Channel presets: a channel's look by name");
  preset->require_subcommand(1);
  CLI::App* save = preset->add_subcommand("save", "Save a channel of a project as a preset");
  save->add_option("name", o->name, "Preset name")->required();
  save->add_option("project", o->project, "The project (.fluxel)")->required();
  save->add_option("--channel", o->channel, "Channel, counted across the datasets from 0")
      ->capture_default_str();
  save->callback([o] {
    const auto [settings, type] = projectChannel(o->project, o->channel);
    writeChannelPreset(ChannelPreset{o->name, capture(settings), type});
    std::printf("saved preset '%s' in %s\n", o->name.c_str(),
                (userConfigDir() / "presets").c_str());
  });
  preset->add_subcommand("list", "List the saved presets")->callback([] {
    for (const std::string& name : listChannelPresets())
      std::printf("%s\n", name.c_str());
  });
  CLI::App* show = preset->add_subcommand("show", "Print a preset's settings");
  show->add_option("name", o->name, "Preset name")->required();
  show->callback([o] { printPatch(readChannelPreset(o->name).settings, ""); });

  CLI::App* defaults =
      app.add_subcommand("defaults", "The settings new data start from (per user)");
  defaults->require_subcommand(1);
  defaults->add_subcommand("show", "Print the saved defaults")->callback([] {
    const UserDefaults d = readUserDefaults();
    printPatch(d.channel, "channel: ");
    printPatch(d.view, "view: ");
  });
  CLI::App* set = defaults->add_subcommand("set", "Set default settings: KEY=VALUE ...");
  set->add_option("assignments", o->sets, "Channel or view settings (`fluxel settings`)")
      ->required();
  set->callback([o] {
    UserDefaults d = readUserDefaults();
    for (const std::string& a : o->sets) {
      const std::size_t eq = a.find('=');
      if (eq == std::string::npos)
        throw Error(ErrorCode::InvalidArgument, "expected KEY=VALUE, got '" + a + "'");
      const std::string key = a.substr(0, eq), value = a.substr(eq + 1);
      auto put = [&](SettingsPatch& patch, const SettingValue& v) {
        std::erase_if(patch.values, [&](const auto& kv) { return kv.first == key; });
        patch.values.emplace_back(key, v);
      };
      if (const auto* s = findSetting(viewSettingsSchema(), key)) {
        put(d.view, parseSetting(*s, value));
      } else if (const auto* c = findSetting(channelSettingsSchema(), key)) {
        put(d.channel, parseSetting(*c, value));
      } else {
        throw Error(ErrorCode::InvalidArgument, "unknown setting '" + key + "'");
      }
    }
    writeUserDefaults(d);
  });
  CLI::App* from = defaults->add_subcommand(
      "save-from", "Save a project channel's look as the default for new data");
  from->add_option("project", o->project, "The project (.fluxel)")->required();
  from->add_option("--channel", o->channel, "Channel, counted across the datasets from 0")
      ->capture_default_str();
  from->callback([o] {
    const ChannelSettings settings = projectChannel(o->project, o->channel).first;
    const std::vector<std::string_view> keys = channelLookKeys();
    UserDefaults d = readUserDefaults();
    d.channel = capture(settings, keys);
    writeUserDefaults(d);
  });
  defaults->add_subcommand("clear", "Forget the saved defaults")->callback([] {
    writeUserDefaults({});
  });
}

}  // namespace fluxel::cli

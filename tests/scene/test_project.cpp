// Projects: the file round trip (every schema setting, pixel-identical
// renders), format versions, unknown keys, atomic saves, missing data,
// presets and user defaults.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/Error.h"
#include "io/AtomicFile.h"
#include "io/ImageJWriter.h"
#include "io/ProjectFile.h"
#include "io/UserConfig.h"
#include "process/SampleGenerator.h"
#include "render/CpuRenderer.h"
#include "render/gl/GlContext.h"
#include "render/gl/GlRenderer.h"
#include "scene/ProjectScene.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

namespace fs = std::filesystem;

using test::readText;
using test::writeText;

// A small two-channel sample written as an ImageJ file in `dir`.
fs::path writeSample(const fs::path& dir, const std::string& name, std::uint64_t seed = 3,
                     std::size_t channels = 2) {
  SampleOptions o;
  o.size = {40, 36, 16};
  o.channels = channels;
  o.seed = seed;
  const fs::path path = dir / name;
  writeImageJHyperstack(generateSample(o), path);
  return path;
}

// A non-default value for a setting, inside its range.
template <typename Owner>
SettingValue otherValue(const Setting<Owner>& s, const Owner& defaults) {
  const SettingValue current = s.get(defaults);
  switch (s.type) {
    case SettingType::Float: {
      // A value the setting keeps (whole-number settings round) and that
      // differs from the default.
      const double lo = std::max(s.min, -1000.0), hi = std::min(s.max, 1000.0);
      for (double f : {0.37, 0.61, 0.83}) {
        const SettingValue v = static_cast<double>(static_cast<float>(lo + f * (hi - lo)));
        Owner probe = defaults;
        s.set(probe, v);
        if (s.get(probe) != current)
          return s.get(probe);
      }
      return current;
    }
    case SettingType::Bool:
      return !std::get<bool>(current);
    case SettingType::Color:
      return glm::vec3(0.25f, 0.5f, 0.75f);
    case SettingType::Vector: {
      if (s.min <= -40.0 && s.max >= 12.5)
        return glm::vec3(12.5f, -40.0f, 7.25f);
      const double lo = s.min, hi = std::min(s.max, 1000.0);
      auto at = [&](double f) { return static_cast<float>(lo + f * (hi - lo)); };
      return glm::vec3(at(0.002), at(0.004), at(0.0075));
    }
    case SettingType::Choice: {
      const std::string& name = std::get<std::string>(current);
      for (std::size_t i = 0; i < s.choices.size(); ++i) {
        if (s.choices[i] == name)
          return std::string(s.choices[(i + 1) % s.choices.size()]);
      }
      return std::string(s.choices.front());
    }
    case SettingType::IndexList:
      return std::vector<std::size_t>{1, 0};
  }
  return current;
}

TEST(ProjectFile, EverySettingSurvivesTheRoundTrip) {
  const fs::path dir = test::scratchDir("project-every-setting");
  const fs::path data = writeSample(dir, "a.tif");
  Project p;
  p.datasets.push_back({"a",
                        {{data.string()}, false, glm::dvec3(0.5, 0.25, 2.0), "µm", 2, 1},
                        {{10.0, -2.5, 4.0}, {0.0, 30.0, 0.0}},
                        0,
                        {ChannelSettings{}, ChannelSettings{}},
                        {},
                        {},
                        {},
                        {}});
  p.views.push_back({{0}, {1}, ViewSettings{}, true, {}});
  p.views.push_back({{0}, {0, 1}, ViewSettings{}, true, {}});
  // A mesh file's part, and a shape.
  MeshSource part;
  part.path = (dir / "brain.surf").string();
  part.part = "LH_R";
  p.meshes.push_back({"neuropil", part, {}, {}});
  p.meshes.push_back({"box", {"", "", ShapeKind::Cylinder, {4.0f, 5.0f, 6.5f}}, {}, {}});
  const MeshSettings meshDefaults;
  for (const auto& s : meshSettingsSchema())
    s.set(p.meshes[1].settings, otherValue(s, meshDefaults));
  p.layout = ViewLayout::SideBySide;
  p.sync = {false, true, true};
  // Each setting changed on its own channel/view copy, so that every key
  // is proven to be read back, not merely left at its default.
  const ChannelSettings channelDefaults;
  for (const auto& s : channelSettingsSchema())
    s.set(p.datasets[0].channels[1], otherValue(s, channelDefaults));
  // Culling needs its region to exist.
  for (std::size_t r = 0; r <= p.datasets[0].channels[1].cullRegion; ++r) {
    ProjectRegion region;
    region.source.labels = (dir / "labels.tif").string();
    region.source.label = static_cast<std::uint32_t>(r + 1);
    p.datasets[0].regions.push_back(region);
  }
  const ViewSettings viewDefaults;
  for (const auto& s : viewSettingsSchema())
    s.set(p.views[1].settings, otherValue(s, viewDefaults));

  const fs::path file = dir / "every.fluxel";
  writeProject(p, file);
  const OpenedProject back = readProject(file);
  ASSERT_TRUE(back.missing.empty());
  const Project& q = back.project;
  ASSERT_EQ(q.datasets.size(), 1u);
  ASSERT_EQ(q.datasets[0].channels.size(), 2u);
  for (const auto& s : channelSettingsSchema()) {
    for (std::size_t c = 0; c < 2; ++c) {
      EXPECT_EQ(formatSetting(s.get(q.datasets[0].channels[c])),
                formatSetting(s.get(p.datasets[0].channels[c])))
          << "channel " << c << " " << s.key;
    }
    EXPECT_NE(formatSetting(s.get(q.datasets[0].channels[1])),
              formatSetting(s.get(channelDefaults)))
        << s.key << " was not changed by the test";
  }
  for (const auto& s : viewSettingsSchema()) {
    for (std::size_t v = 0; v < 2; ++v) {
      EXPECT_EQ(formatSetting(s.get(q.views[v].settings)),
                formatSetting(s.get(p.views[v].settings)))
          << "view " << v << " " << s.key;
    }
    EXPECT_NE(formatSetting(s.get(q.views[1].settings)), formatSetting(s.get(viewDefaults)))
        << s.key << " was not changed by the test";
  }
  EXPECT_EQ(q.datasets[0].source.paths, p.datasets[0].source.paths);
  EXPECT_EQ(*q.datasets[0].source.spacing, *p.datasets[0].source.spacing);
  EXPECT_EQ(*q.datasets[0].source.unit, "µm");
  EXPECT_EQ(q.datasets[0].source.series.value_or(0), 2u);
  EXPECT_EQ(q.datasets[0].source.level.value_or(0), 1u);
  EXPECT_EQ(q.datasets[0].placement, p.datasets[0].placement);
  ASSERT_EQ(q.meshes.size(), 2u);
  EXPECT_EQ(q.meshes[0].name, "neuropil");
  EXPECT_EQ(q.meshes[0].source, p.meshes[0].source);
  EXPECT_EQ(q.meshes[1].source, p.meshes[1].source);
  for (const auto& s : meshSettingsSchema()) {
    for (std::size_t m = 0; m < 2; ++m) {
      EXPECT_EQ(formatSetting(s.get(q.meshes[m].settings)),
                formatSetting(s.get(p.meshes[m].settings)))
          << "mesh " << m << " " << s.key;
    }
    EXPECT_NE(formatSetting(s.get(q.meshes[1].settings)), formatSetting(s.get(meshDefaults)))
        << s.key << " was not changed by the test";
  }
  EXPECT_EQ(q.views[0].meshes, (std::vector<std::size_t>{1}));
  EXPECT_EQ(q.views[1].meshes, (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(q.layout, ViewLayout::SideBySide);
  EXPECT_TRUE(q.views[1].synchronized);
  EXPECT_FALSE(q.sync.rotation);
  EXPECT_TRUE(q.sync.pan);
  // Writing what was read gives the same file, byte for byte.
  EXPECT_EQ(formatProject(q, file), readText(file));
}

TEST(ProjectFile, ReopenedProjectRendersTheSamePixels) {
  const fs::path dir = test::scratchDir("project-pixels");
  ProjectScene scene;
  addDataset(scene, DataSource{{writeSample(dir, "a.tif").string()}, false, {}, {}, {}, {}});
  scene.project.views.push_back(scene.project.views[0]);
  scene.project.layout = ViewLayout::SideBySide;
  ProjectView& second = scene.project.views[1];
  second.settings.mode = RenderMode::Layered;
  second.settings.layerOrder = {1, 0};
  second.settings.camera.rotation = {20, -30, 5};
  second.settings.camera.zoom = 1.3f;
  second.settings.depthCue = true;
  second.settings.background = {0.1f, 0.1f, 0.2f};
  ChannelSettings& c1 = scene.project.datasets[0].channels[1];
  c1.gamma = 1.7f;
  c1.offset = 0.6f;
  c1.boundary = 0.05f;
  c1.color = {1.0f, 0.45f, 0.1f};
  // A translucent shape in both views and a mesh file in the second, moved.
  addPreparedMeshes(scene, prepareShape(ShapeKind::Ellipsoid, {4, 3, 6}, {3, 2, 4}));
  addPreparedMeshes(
      scene, prepareMeshFile((test::sharedData() / "meshes/tetrahedron.surf").string()), {1});
  scene.project.meshes[1].settings.scale = glm::vec3(1.5f);
  scene.project.meshes[1].settings.translate = {4, 4, 5};
  scene.project.views[1].settings.peelLayers = 2;

  const fs::path file = dir / "p.fluxel";
  writeProject(scene.project, file);
  const ProjectScene reopened = loadScene(readProject(file).project);
  ASSERT_EQ(reopened.meshes.size(), 2u);
  EXPECT_TRUE(reopened.meshes[1].mesh) << reopened.meshes[1].problem;
  EXPECT_EQ(reopened.project.views[1].meshes, (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(viewRequest(reopened, 1, 32, 32).meshes.size(), 2u);

  GlContext context;
  GlRenderer gl;
  CpuRenderer cpu;
  for (Renderer* r : {static_cast<Renderer*>(&gl), static_cast<Renderer*>(&cpu)}) {
    const Image before = renderLayout(*r, scene, 96, 48);
    const Image after = renderLayout(*r, reopened, 96, 48);
    EXPECT_EQ(before.rgba, after.rgba);
    int brightest = 0;
    for (std::size_t i = 0; i < before.rgba.size(); i += 4)
      brightest = std::max<int>(brightest, before.rgba[i + 1]);
    EXPECT_GT(brightest, 30) << "the picture is empty: the test would prove nothing";
  }
}

// A version-1 file as written when the format began. It must keep opening,
// to the same values, whatever the format becomes.
TEST(ProjectFile, VersionOneFileStillOpens) {
  const fs::path dir = test::scratchDir("project-v1");
  writeSample(dir, "sample.tif");
  fs::copy_file(test::sourceDir() / "tests/fixtures/projects/version1.fluxel", dir / "v1.fluxel");
  const OpenedProject opened = readProject(dir / "v1.fluxel");
  EXPECT_TRUE(opened.missing.empty());
  const Project& p = opened.project;
  ASSERT_EQ(p.datasets.size(), 1u);
  EXPECT_EQ(p.datasets[0].name, "sample");
  EXPECT_EQ(p.datasets[0].source.paths[0], (dir / "sample.tif").string());
  ASSERT_EQ(p.datasets[0].channels.size(), 2u);
  EXPECT_FLOAT_EQ(p.datasets[0].channels[0].alpha, 0.35f);
  EXPECT_FLOAT_EQ(p.datasets[0].channels[0].rangeMax, 180.0f);
  EXPECT_EQ(p.datasets[0].channels[1].color, glm::vec3(1, 0, 1));
  EXPECT_FALSE(p.datasets[0].channels[1].shading);
  ASSERT_EQ(p.views.size(), 2u);
  EXPECT_EQ(p.views[1].settings.mode, RenderMode::Composite);
  EXPECT_EQ(p.views[1].settings.camera.rotation, glm::vec3(10, 45, 0));
  EXPECT_EQ(p.layout, ViewLayout::SideBySide);
  // Migrated to version 2: no meshes, views that show none, four layers.
  EXPECT_TRUE(p.meshes.empty());
  EXPECT_TRUE(p.views[0].meshes.empty());
  EXPECT_EQ(p.views[1].settings.peelLayers, 4);
  // Saved again, it is a file of the current version that reads back the same.
  const std::string saved = formatProject(p, dir / "v3.fluxel");
  EXPECT_NE(saved.find("\"version\": " + std::to_string(kProjectFormatVersion)), std::string::npos);
  EXPECT_NE(saved.find("\"meshes\": []"), std::string::npos);
  const ProjectScene scene = loadScene(p);
  GlContext context;
  GlRenderer gl;
  EXPECT_EQ(renderLayout(gl, scene, 64, 32).width, 64u);
}

TEST(ProjectFile, UnknownKeysFromANewerVersionAreKept) {
  const fs::path dir = test::scratchDir("project-unknown");
  writeSample(dir, "sample.tif");
  nlohmann::json doc = nlohmann::json::parse(
      readText(test::sourceDir() / "tests/fixtures/projects/version1.fluxel"));
  doc["version"] = kProjectFormatVersion + 1;
  doc["movies"] = {{{"path", "turn.mp4"}, {"frames", 120}}};
  doc["datasets"][0]["acquisition"] = {{"objective", "63x"}};
  doc["datasets"][0]["channels"][1]["emission_nm"] = 520;
  doc["views"][0]["clip_planes"] = {0.1, 0.9};
  const fs::path file = dir / "newer.fluxel";
  writeText(file, doc.dump());
  const OpenedProject opened = readProject(file);
  ASSERT_EQ(opened.notes.size(), 1u);
  EXPECT_NE(opened.notes[0].find("newer"), std::string::npos);
  writeProject(opened.project, file);
  const nlohmann::json back = nlohmann::json::parse(readText(file));
  EXPECT_EQ(back["movies"], doc["movies"]);
  EXPECT_EQ(back["datasets"][0]["acquisition"], doc["datasets"][0]["acquisition"]);
  EXPECT_EQ(back["datasets"][0]["channels"][1]["emission_nm"], 520);
  EXPECT_EQ(back["views"][0]["clip_planes"], doc["views"][0]["clip_planes"]);
  EXPECT_EQ(back["datasets"][0]["channels"][0]["alpha"], 0.35);
}

TEST(ProjectFile, BadFilesGiveErrorsNamingTheFileAndThePlace) {
  const fs::path dir = test::scratchDir("project-bad");
  writeSample(dir, "sample.tif");
  const std::string good = readText(test::sourceDir() / "tests/fixtures/projects/version1.fluxel");
  auto expectError = [&](const std::string& text, const std::string& fragment) {
    const fs::path file = dir / "bad.fluxel";
    writeText(file, text);
    try {
      readProject(file);
      ADD_FAILURE() << "no error for: " << fragment;
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("bad.fluxel"), std::string::npos) << what;
      EXPECT_NE(what.find(fragment), std::string::npos) << what;
    }
  };
  expectError("{ not json", "not valid JSON");
  expectError("{\"format\": \"something-else\", \"version\": 1}", "not a fluxel project");
  nlohmann::json doc = nlohmann::json::parse(good);
  doc["datasets"][0]["channels"][0]["alpha"] = 3.0;
  expectError(doc.dump(), "datasets[0].channels[0]");
  doc = nlohmann::json::parse(good);
  doc["views"][0]["mode"] = "sideways";
  expectError(doc.dump(), "sideways");
  doc = nlohmann::json::parse(good);
  doc["views"][0]["datasets"] = {4};
  expectError(doc.dump(), "dataset 4 does not exist");
  doc = nlohmann::json::parse(good);
  doc.erase("version");
  expectError(doc.dump(), "'version' is missing");
  EXPECT_THROW(readProject(dir / "absent.fluxel"), Error);
}

TEST(ProjectFile, AFailedSaveLeavesTheOldFileIntact) {
  const fs::path dir = test::scratchDir("project-failed-save");
  const fs::path file = dir / "p.fluxel";
  writeText(file, "previous contents\n");
  // A writer that fails halfway.
  EXPECT_THROW(writeFileAtomically(file,
                                   [](const fs::path& temp) {
                                     std::ofstream(temp) << "half of a new fi";
                                     throw Error(ErrorCode::WriteFailed, temp, "disk full");
                                   }),
               Error);
  EXPECT_EQ(readText(file), "previous contents\n");
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir))
    ++entries;
  EXPECT_EQ(entries, 1u) << "the temporary file was not removed";
  // A save into a folder that does not exist fails cleanly.
  EXPECT_THROW(writeProject(Project{}, dir / "no" / "such" / "p.fluxel"), Error);
}

TEST(ProjectFile, AKilledWriterLeavesTheOldFileIntact) {
  const fs::path dir = test::scratchDir("project-killed-save");
  writeSample(dir, "sample.tif");
  const fs::path file = dir / "p.fluxel";
  fs::copy_file(test::sourceDir() / "tests/fixtures/projects/version1.fluxel", file);
  const std::string before = readText(file);
  Project big = readProject(file).project;
  for (int i = 0; i < 200; ++i)
    big.datasets.push_back(big.datasets[0]);
  const std::string text = formatProject(big, file);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    writeFileAtomically(file, [&](const fs::path& temp) {
      std::ofstream out(temp, std::ios::binary);
      out << text.substr(0, text.size() / 2);
      out.flush();
      ::kill(::getpid(), SIGKILL);  // dies midway, as a crash or power cut would
    });
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(readText(file), before);
  EXPECT_EQ(readProject(file).project.datasets.size(), 1u);
}

TEST(ProjectFile, MissingDataStillOpensAndIsReported) {
  const fs::path dir = test::scratchDir("project-missing");
  fs::create_directories(dir / "data");
  const fs::path data = writeSample(dir / "data", "a.tif");
  ProjectScene scene;
  addDataset(scene, DataSource{{data.string()}, false, {}, {}, {}, {}});
  scene.project.datasets[0].channels[0].gamma = 2.5f;
  const fs::path file = dir / "p.fluxel";
  writeProject(scene.project, file);
  fs::create_directories(dir / "elsewhere");
  fs::rename(data, dir / "elsewhere" / "a.tif");

  const OpenedProject opened = readProject(file);
  ASSERT_EQ(opened.missing.size(), 1u);
  EXPECT_EQ(opened.missing[0].dataset, 0u);
  EXPECT_EQ(opened.missing[0].path, data.string());
  ProjectScene loaded = loadScene(opened.project);
  EXPECT_FALSE(loaded.datasets[0].data);
  EXPECT_NE(loaded.datasets[0].problem.find("a.tif"), std::string::npos);
  EXPECT_FLOAT_EQ(loaded.project.datasets[0].channels[0].gamma, 2.5f);  // not dropped
  try {
    viewRequest(loaded, 0, 32, 32);
    ADD_FAILURE() << "a view of missing data rendered";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("a.tif"), std::string::npos) << e.what();
  }
  // Saving the project without its data keeps path and settings.
  writeProject(loaded.project, file);
  EXPECT_EQ(readProject(file).missing.size(), 1u);
  // The user points to the new place.
  relocateDataset(loaded.project, 0, {(dir / "elsewhere" / "a.tif").string()});
  loadDataset(loaded, 0);
  ASSERT_TRUE(loaded.datasets[0].data);
  EXPECT_FLOAT_EQ(loaded.project.datasets[0].channels[0].gamma, 2.5f);
  EXPECT_NO_THROW(viewRequest(loaded, 0, 32, 32));
}

TEST(ProjectFile, AFolderMovedWithItsProjectResolvesRelativePaths) {
  const fs::path dir = test::scratchDir("project-moved-folder");
  fs::create_directories(dir / "study" / "raw");
  const fs::path data = writeSample(dir / "study" / "raw", "a.tif");
  ProjectScene scene;
  addDataset(scene, DataSource{{data.string()}, false, {}, {}, {}, {}});
  writeProject(scene.project, dir / "study" / "p.fluxel");
  fs::rename(dir / "study", dir / "moved");
  const OpenedProject opened = readProject(dir / "moved" / "p.fluxel");
  EXPECT_TRUE(opened.missing.empty());
  EXPECT_EQ(opened.project.datasets[0].source.paths[0], (dir / "moved" / "raw" / "a.tif").string());
}

TEST(Presets, IntensitiesFollowTheTargetRange) {
  ChannelSettings source;
  source.rangeMin = 10;
  source.rangeMax = 200;
  source.gamma = 2.0f;
  source.low = 0.2f;
  const ChannelPreset preset{"p", capture(source), VoxelType::UInt8};
  ChannelSettings target;
  target.rangeMin = 500;
  target.rangeMax = 30000;
  ChannelSettings t = target;
  applyPreset(preset, t, VoxelType::UInt16, PresetRange::ScaleToType);
  EXPECT_FLOAT_EQ(t.rangeMin, 10.0f * 257.0f);
  EXPECT_FLOAT_EQ(t.rangeMax, 200.0f * 257.0f);
  EXPECT_FLOAT_EQ(t.gamma, 2.0f);
  EXPECT_FLOAT_EQ(t.low, 0.2f);
  t = target;
  applyPreset(preset, t, VoxelType::UInt16, PresetRange::KeepTarget);
  EXPECT_FLOAT_EQ(t.rangeMin, 500.0f);
  EXPECT_FLOAT_EQ(t.rangeMax, 30000.0f);
  EXPECT_FLOAT_EQ(t.gamma, 2.0f);
  t = target;
  applyPreset(preset, t, VoxelType::UInt16, PresetRange::Keep);
  EXPECT_FLOAT_EQ(t.rangeMax, 200.0f);
}

TEST(Presets, SavedListedAndReadBackInTheUserFolder) {
  const fs::path dir = test::scratchDir("presets");
  ChannelSettings s;
  s.color = {0.2f, 0.9f, 0.4f};
  s.shininess = 64;
  writeChannelPreset({"axons 63x", capture(s), VoxelType::UInt16}, dir);
  writeChannelPreset({"nuclei", capture(ChannelSettings{}), VoxelType::UInt8}, dir);
  EXPECT_EQ(listChannelPresets(dir), (std::vector<std::string>{"axons 63x", "nuclei"}));
  const ChannelPreset back = readChannelPreset("axons 63x", dir);
  EXPECT_EQ(back.sourceType, VoxelType::UInt16);
  ChannelSettings applied;
  apply(back.settings, applied);
  EXPECT_EQ(applied.color, s.color);
  EXPECT_FLOAT_EQ(applied.shininess, 64.0f);
  EXPECT_THROW(writeChannelPreset({"../escape", capture(s), VoxelType::UInt8}, dir), Error);
  EXPECT_THROW(readChannelPreset("absent", dir), Error);
}

TEST(UserDefaultsTest, NewDataStartFromThem) {
  const fs::path dir = test::scratchDir("user-defaults");
  EXPECT_TRUE(readUserDefaults(dir).channel.empty());  // no file yet
  ChannelSettings look;
  look.gamma = 1.8f;
  look.shading = false;
  ViewSettings view;
  view.mode = RenderMode::Layered;
  writeUserDefaults({capture(look, {"gamma", "shading"}), capture(view, {"mode"})}, dir);
  const UserDefaults d = readUserDefaults(dir);
  ProjectScene scene;
  addDataset(scene, DataSource{{writeSample(dir, "a.tif").string()}, false, {}, {}, {}, {}}, d);
  const ProjectScene plain = [&] {
    ProjectScene s;
    addDataset(s, DataSource{{(dir / "a.tif").string()}, false, {}, {}, {}, {}});
    return s;
  }();
  for (std::size_t c = 0; c < 2; ++c) {
    const ChannelSettings& got = scene.project.datasets[0].channels[c];
    const ChannelSettings& fresh = plain.project.datasets[0].channels[c];
    EXPECT_FLOAT_EQ(got.gamma, 1.8f);
    EXPECT_FALSE(got.shading);
    EXPECT_EQ(got.color, fresh.color);              // still from the data
    EXPECT_FLOAT_EQ(got.rangeMax, fresh.rangeMax);  // still auto levels
  }
  EXPECT_EQ(scene.project.views[0].settings.mode, RenderMode::Layered);
  writeText(dir / "defaults.json", R"({"channel": {"no_such_key": 1}})");
  EXPECT_THROW(readUserDefaults(dir), Error);
}

TEST(Layout, ViewsTileTheImage) {
  const fs::path dir = test::scratchDir("layout");
  ProjectScene scene;
  addDataset(scene, DataSource{{writeSample(dir, "a.tif").string()}, false, {}, {}, {}, {}});
  scene.project.views.push_back(scene.project.views[0]);
  scene.project.views[1].settings.camera.rotation = {0, 90, 0};
  scene.project.layout = ViewLayout::SideBySide;
  CpuRenderer cpu;
  const Image whole = renderLayout(cpu, scene, 80, 40);
  const Image right = renderView(cpu, scene, 1, 40, 40);
  for (std::size_t y = 0; y < 40; ++y) {
    for (std::size_t x = 0; x < 40; ++x) {
      for (int k = 0; k < 4; ++k)
        ASSERT_EQ(whole.pixel(40 + x, y)[k], right.pixel(x, y)[k]);
    }
  }
  // Synchronized views follow the one the user moved.
  scene.project.views[0].synchronized = scene.project.views[1].synchronized = true;
  scene.project.views[0].settings.camera.rotation = {5, 6, 7};
  scene.project.views[0].settings.camera.zoom = 3;
  synchronizeViews(scene.project, 0);
  EXPECT_EQ(scene.project.views[1].settings.camera.rotation, glm::vec3(5, 6, 7));
  EXPECT_FLOAT_EQ(scene.project.views[1].settings.camera.zoom, 1.0f);  // zoom not synced
}

TEST(ProjectScene, LoadingReportsProgressOverAllDatasetsAndCancels) {
  const fs::path dir = test::scratchDir("scene-progress");
  ProjectScene scene;
  addDataset(scene, DataSource{{writeSample(dir, "a.tif").string()}, false, {}, {}, {}, {}});
  addDataset(scene, DataSource{{writeSample(dir, "b.tif", 4).string()}, false, {}, {}, {}, {}});
  std::vector<double> heard;
  const ProjectScene loaded = loadScene(scene.project, {}, [&](double f) {
    heard.push_back(f);
    return true;
  });
  ASSERT_TRUE(loaded.datasets[0].data && loaded.datasets[1].data);
  ASSERT_GT(heard.size(), 4u);
  EXPECT_TRUE(std::is_sorted(heard.begin(), heard.end()));
  EXPECT_EQ(heard.front(), 0.0);
  EXPECT_GE(heard.back(), 0.9);
  EXPECT_LE(heard.back(), 1.0);
  // Half-way through the second dataset the load stops with Cancelled,
  // not a missing dataset.
  try {
    loadScene(scene.project, {}, [](double f) { return f < 0.75; });
    FAIL() << "not cancelled";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::Cancelled);
  }
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

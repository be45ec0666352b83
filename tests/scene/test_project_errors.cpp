// A damaged project file gives an Error that names the file and the place
// at fault (the key, the view as the viewer numbers it) and says what to do;
// never another exception, never a crash.
#include <gtest/gtest.h>

#include <unistd.h>

#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/Error.h"
#include "io/ImageJWriter.h"
#include "io/ProjectFile.h"
#include "process/SampleGenerator.h"
#include "render/CpuRenderer.h"
#include "scene/ProjectScene.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

using test::readText;
using test::writeText;

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

class ProjectErrors : public ::testing::Test {
 public:
  static void SetUpTestSuite() {
    // CTest runs each test of the suite in its own process, side by side:
    // each process writes its own files.
    dir_ = test::scratchDir("project-errors-" + std::to_string(::getpid()));
    SampleOptions o;
    o.size = {24, 20, 8};
    o.channels = 2;
    o.seed = 5;
    const fs::path data = dir_ / "sample.tif";
    writeImageJHyperstack(generateSample(o), data);
    ProjectScene scene;
    addDataset(scene, DataSource{{data.string()}, false, {}, {}, {}, {}});
    scene.project.views.push_back(scene.project.views[0]);
    scene.project.layout = ViewLayout::SideBySide;
    const fs::path saved = dir_ / "saved.fluxel";
    writeProject(scene.project, saved);
    saved_ = readText(saved);
  }

  // The saved project, as JSON to change.
  static json saved() { return json::parse(saved_); }

  // Writes `text` as P.fluxel, reads it, loads it and draws its layout:
  // the message of the Error that stops it, empty when none does.
  static std::string failure(const std::string& text) {
    const fs::path file = dir_ / "P.fluxel";
    writeText(file, text);
    try {
      const OpenedProject opened = readProject(file);
      const ProjectScene scene = loadProjectScene(opened.project, file);
      CpuRenderer renderer;
      renderLayout(renderer, scene, 24, 16);
      for (std::size_t v = 0; v < scene.project.views.size(); ++v)
        renderView(renderer, scene, v, 16, 16);
      return {};
    } catch (const Error& e) {
      const std::string message = e.what();
      return message.empty() ? "(an Error without a message)" : message;
    }
  }

  static std::string failure(const json& doc) { return failure(doc.dump(2)); }

  static fs::path dir_;
  static std::string saved_;
};
fs::path ProjectErrors::dir_;
std::string ProjectErrors::saved_;

TEST_F(ProjectErrors, TheSavedProjectRenders) {
  EXPECT_EQ(failure(saved_), "");
}

TEST_F(ProjectErrors, AViewWithItsDatasetsKeyMisspeltNamesTheView) {
  json doc = saved();
  json& view = doc["views"][1];
  view["datasetz"] = view["datasets"];
  view.erase("datasets");
  view["meshes"] = json::array();
  const std::string message = failure(doc);
  EXPECT_TRUE(contains(message, "P.fluxel: views[1] (View 2): shows no dataset")) << message;
  EXPECT_TRUE(contains(message, "list the datasets it shows in \"datasets\"")) << message;
}

TEST_F(ProjectErrors, AViewWhoseDatasetLineWasDeletedNamesTheView) {
  // The line "0" inside the first view's "datasets": [ … ] taken out.
  std::istringstream lines(saved_);
  std::string text, line;
  bool inViews = false, inList = false, deleted = false;
  while (std::getline(lines, line)) {
    inViews = inViews || contains(line, "\"views\"");
    if (inViews && !deleted && contains(line, "\"datasets\": [")) {
      inList = true;
    } else if (inList && !deleted) {
      deleted = true;
      continue;
    }
    text += line + "\n";
  }
  ASSERT_TRUE(deleted);
  const std::string message = failure(text);
  EXPECT_TRUE(contains(message, "P.fluxel")) << message;
  EXPECT_TRUE(contains(message, "views[0] (View 1) shows no dataset")) << message;
  EXPECT_TRUE(contains(message, "\"datasets\"")) << message;
}

TEST_F(ProjectErrors, ADisplayRangeUpsideDownNamesTheChannelAndTheFix) {
  json doc = saved();
  doc["datasets"][0]["channels"][1]["range_min"] = 690;
  doc["datasets"][0]["channels"][1]["range_max"] = 1.5;
  EXPECT_EQ(failure(doc),
            (dir_ / "P.fluxel").string() +
                ": datasets[0].channels[1]: range_max 1.5 is below range_min 690; set range_max "
                "above range_min");
  doc["datasets"][0]["channels"][1]["range_max"] = 690;
  EXPECT_TRUE(contains(failure(doc), "datasets[0].channels[1]: range_max 690 equals range_min"));
  // Drawn with each time point's own range, the stored one does not matter.
  doc["datasets"][0]["channels"][1]["levels_per_time_point"] = true;
  EXPECT_EQ(failure(doc), "");
}

TEST_F(ProjectErrors, BadValuesNameTheirKey) {
  struct Case {
    std::function<void(json&)> change;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {[](json& d) { d["datasets"][0]["channels"][0]["cull"] = "sideways"; },
       "datasets[0].channels[0]"},
      {[](json& d) { d["datasets"][0]["channels"][0]["visible"] = "maybe"; },
       "datasets[0].channels[0]"},
      {[](json& d) { d["datasets"][0]["frame"] = -1; },
       "datasets[0].frame: is -1, expected a time point index"},
      {[](json& d) { d["datasets"][0]["frame"] = 1.5; }, "datasets[0].frame: is 1.5"},
      {[](json& d) { d["views"][0]["datasets"] = {-1}; }, "views[0].datasets: is [-1]"},
      {[](json& d) { d["views"][0]["datasets"] = {3}; },
       "views[0].datasets: dataset 3 does not exist"},
      {[](json& d) { d["datasets"][0]["series"] = -2; }, "datasets[0].series: is -2"},
      {[](json& d) { d["views"][0]["mode"] = 7; }, "views[0]"},
      {[](json& d) { d["datasets"][0].erase("channels"); }, "datasets[0]: 'channels' is missing"},
  };
  for (const Case& c : cases) {
    json doc = saved();
    c.change(doc);
    const std::string message = failure(doc);
    EXPECT_TRUE(contains(message, "P.fluxel: ")) << message;
    EXPECT_TRUE(contains(message, c.expected)) << c.expected << " in: " << message;
  }
}

TEST_F(ProjectErrors, AFrameBeyondTheDataNamesTheProject) {
  json doc = saved();
  doc["datasets"][0]["frame"] = 7;  // the sample has one time point
  const std::string message = failure(doc);
  EXPECT_TRUE(contains(message, "P.fluxel: ")) << message;
  EXPECT_FALSE(message.empty());
}

// Every place of a JSON document, as a list of steps (member keys, array
// indices), the document itself first.
void places(const json& node, std::vector<json::json_pointer>& out, const json::json_pointer& at) {
  out.push_back(at);
  if (node.is_object()) {
    for (const auto& [key, value] : node.items())
      places(value, out, at / key);
  } else if (node.is_array()) {
    for (std::size_t i = 0; i < node.size(); ++i)
      places(node[i], out, at / i);
  }
}

TEST_F(ProjectErrors, RandomEditsGiveOnlyErrorsNamingTheProject) {
  const json original = saved();
  std::vector<json::json_pointer> all;
  places(original, all, json::json_pointer());
  const std::vector<json> values = {
      -1,      0,    1,     1.5,     -1e30,         1e30,           4294967297.0,          "",
      "bogus", true, false, nullptr, json::array(), json::object(), json::array({0, 1, 2})};
  std::mt19937 random(20240611);
  int failures = 0, renders = 0;
  for (int round = 0; round < 200; ++round) {
    json doc = original;
    const json::json_pointer at = all[1 + random() % (all.size() - 1)];
    const json::json_pointer parent = at.parent_pointer();
    const std::string key = at.back();
    json& container = doc[parent];
    std::string edit;
    switch (random() % 4) {
      case 0:
      case 1:
        doc[at] = values[random() % values.size()];
        edit = "set " + at.to_string() + " to " + doc[at].dump();
        break;
      case 2:
        if (container.is_object()) {
          container.erase(key);
        } else {
          container.erase(static_cast<std::size_t>(std::stoul(key)));
        }
        edit = "deleted " + at.to_string();
        break;
      default:
        if (container.is_object()) {
          json value = container[key];
          container.erase(key);
          container[key + "s"] = value;  // a misspelt key
          edit = "renamed " + at.to_string() + " to " + key + "s";
        } else {
          container.push_back(container[std::stoul(key)]);
          edit = "repeated " + at.to_string();
        }
        break;
    }
    SCOPED_TRACE(edit);
    try {
      const std::string message = failure(doc);
      if (message.empty()) {
        ++renders;
      } else {
        ++failures;
        EXPECT_TRUE(contains(message, "P.fluxel")) << message;
      }
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not a fluxel::Error: " << e.what();
    }
  }
  // Both outcomes were seen: the edits reached what matters and what not.
  EXPECT_GT(failures, 10);
  EXPECT_GT(renders, 10);
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

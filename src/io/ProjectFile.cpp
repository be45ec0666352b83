#include "io/ProjectFile.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/Error.h"
#include "io/AtomicFile.h"
#include "io/JsonText.h"
#include "io/MovieFile.h"
#include "io/ReaderRegistry.h"
#include "io/SettingsJson.h"

namespace fluxel {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace {

constexpr const char* kFormatName = "fluxel-project";
constexpr std::size_t kMaxProjectBytes = std::size_t{64} << 20;

// Migration steps: steps[v - 1] turns a version-v document into v + 1.
// Each change of the format appends one, and the files of every earlier
// version kept in the tests must still open.
const std::vector<std::function<void(json&)>>& migrations() {
  static const std::vector<std::function<void(json&)>> steps = {
      // 1 → 2: meshes. A project of version 1 has none, and its views show
      // none.
      [](json& doc) {
        if (!doc.contains("meshes"))
          doc["meshes"] = json::array();
        if (doc.contains("views") && doc["views"].is_array()) {
          for (json& view : doc["views"]) {
            if (view.is_object() && !view.contains("meshes"))
              view["meshes"] = json::array();
          }
        }
      },
      // 2 → 3: regions (culling and region looks). A project of version 2
      // has none; its channels cull nothing.
      [](json&) {},
      // 3 → 4: a dataset may name the series of a file holding several
      // and a pyramid's level. A project of version 3 read the first
      // series at the finest level, as a dataset naming neither does.
      [](json&) {},
  };
  return steps;
}

json unknownToJson(const UnknownKeys& unknown) {
  return unknown.json.empty() ? json::object() : json::parse(unknown.json);
}

UnknownKeys jsonToUnknown(const json& rest) {
  return UnknownKeys{rest.empty() ? std::string() : rest.dump()};
}

// Keys of `object` other than `known`.
json othersThan(const json& object, std::initializer_list<const char*> known) {
  json rest = json::object();
  for (const auto& [key, value] : object.items()) {
    bool isKnown = false;
    for (const char* k : known)
      isKnown = isKnown || key == k;
    if (!isKnown)
      rest[key] = value;
  }
  return rest;
}

// Merges unknown keys back without letting them replace known ones.
void mergeUnknown(json& object, const UnknownKeys& unknown) {
  const json extra = unknownToJson(unknown);  // alive through the loop
  for (const auto& [key, value] : extra.items()) {
    if (!object.contains(key))
      object[key] = value;
  }
}

bool pathExists(const fs::path& p) {
  std::error_code ec;
  if (isFilePattern(p))
    return fs::is_directory(p.parent_path().empty() ? fs::path(".") : p.parent_path(), ec);
  if (!fs::exists(p, ec)) {
    // One file per time point: there when its first file is.
    if (const auto files = timePointFiles(p))
      return fs::exists(files->front(), ec);
    return false;
  }
  return true;
}

// A number as a user wrote it: 1.5, 690, 1e+30.
std::string number(double value) {
  std::ostringstream text;
  text << value;
  return text.str();
}

class ProjectReader {
 public:
  explicit ProjectReader(const fs::path& file) : file_(file) {}

  [[noreturn]] void fail(const std::string& where, const std::string& why) const {
    throw Error(ErrorCode::Inconsistent, file_, where + ": " + why);
  }

  const json& member(const json& object, const char* key, const std::string& where) const {
    if (!object.contains(key))
      fail(where, std::string("'") + key + "' is missing");
    return object.at(key);
  }

  template <typename T>
  T get(const json& value, const std::string& where, const char* expected) const {
    // A count or an index: json converts -1 and 1.5 to one without a word.
    const auto countable = [](const json& v) { return v.is_number_unsigned(); };
    bool fits = true;
    if constexpr (std::is_unsigned_v<T> && !std::is_same_v<T, bool>) {
      fits = countable(value);
    } else if constexpr (std::is_same_v<T, std::vector<std::size_t>>) {
      fits = !value.is_array() || std::all_of(value.begin(), value.end(), countable);
    }
    try {
      if (fits)
        return value.get<T>();
    } catch (const json::exception&) {
    }
    fail(where, "is " + value.dump() + ", expected " + expected);
  }

  // The places a stored path may be, in order: relative to the project,
  // as stored (absolute), then the file name beside the project. `stored`
  // is the absolute path as written (or the first candidate).
  std::vector<fs::path> candidates(const json& entry, const std::string& where,
                                   std::string& stored) const {
    std::string relative, absolute;
    if (entry.is_string()) {
      absolute = entry.get<std::string>();
    } else if (entry.is_object()) {
      if (entry.contains("relative"))
        relative = get<std::string>(entry["relative"], where + ".relative", "a path");
      if (entry.contains("absolute"))
        absolute = get<std::string>(entry["absolute"], where + ".absolute", "a path");
    } else {
      fail(where, "expected a path");
    }
    if (relative.empty() && absolute.empty())
      fail(where, "names no file");
    const fs::path base = fs::absolute(file_).parent_path();
    std::vector<fs::path> places;
    if (!relative.empty())
      places.push_back((base / relative).lexically_normal());
    if (!absolute.empty())
      places.push_back(fs::path(absolute));
    const fs::path name = fs::path(absolute.empty() ? relative : absolute).filename();
    if (!name.empty())
      places.push_back(base / name);
    stored = absolute.empty() ? places.front().string() : absolute;
    return places;
  }

  // Resolves a stored data path: the first candidate that exists; a
  // missing one is reported in `out` and kept as stored.
  std::string resolve(const json& entry, const std::string& where, OpenedProject& out,
                      std::size_t dataset) const {
    std::string stored;
    const std::vector<fs::path> places = candidates(entry, where, stored);
    for (const fs::path& c : places) {
      if (pathExists(c))
        return c.string();
    }
    MissingData missing;
    missing.dataset = dataset;
    missing.path = stored;
    for (const fs::path& c : places)
      missing.tried.push_back(c.string());
    out.missing.push_back(missing);
    return missing.path;  // kept, so saving again loses nothing
  }

  ProjectDataset dataset(const json& d, std::size_t index, OpenedProject& out) const {
    const std::string where = "datasets[" + std::to_string(index) + "]";
    if (!d.is_object())
      fail(where, "is not an object");
    ProjectDataset ds;
    if (d.contains("name"))
      ds.name = get<std::string>(d["name"], where + ".name", "text");
    const json& paths = member(d, "paths", where);
    if (!paths.is_array() || paths.empty())
      fail(where + ".paths", "expected a list of files");
    for (std::size_t i = 0; i < paths.size(); ++i) {
      ds.source.paths.push_back(
          resolve(paths[i], where + ".paths[" + std::to_string(i) + "]", out, index));
    }
    if (d.contains("files_are_channels"))
      ds.source.filesAreChannels = get<bool>(d["files_are_channels"], where, "true or false");
    if (d.contains("spacing") && !d["spacing"].is_null()) {
      const auto s = get<std::vector<double>>(d["spacing"], where + ".spacing", "[x, y, z]");
      if (s.size() != 3 || !(s[0] > 0 && s[1] > 0 && s[2] > 0))
        fail(where + ".spacing", "expected three positive numbers");
      ds.source.spacing = glm::dvec3(s[0], s[1], s[2]);
    }
    if (d.contains("unit") && !d["unit"].is_null())
      ds.source.unit = get<std::string>(d["unit"], where + ".unit", "text");
    if (d.contains("series") && !d["series"].is_null())
      ds.source.series = get<std::size_t>(d["series"], where + ".series", "a series index");
    if (d.contains("level") && !d["level"].is_null())
      ds.source.level = get<std::size_t>(d["level"], where + ".level", "a resolution level");
    if (d.contains("frame"))
      ds.frame = get<std::size_t>(d["frame"], where + ".frame", "a time point index");
    if (d.contains("placement")) {
      const json& placement = d["placement"];
      if (!placement.is_object())
        fail(where + ".placement", "expected { \"offset\": [x, y, z], \"rotation\": [x, y, z] }");
      for (const auto& [key, target] :
           {std::pair<const char*, glm::dvec3*>{"offset", &ds.placement.offset},
            {"rotation", &ds.placement.rotation}}) {
        if (!placement.contains(key))
          continue;
        const auto v =
            get<std::vector<double>>(placement[key], where + ".placement." + key, "[x, y, z]");
        if (v.size() != 3 || !std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]))
          fail(where + ".placement." + key, "expected three numbers");
        *target = glm::dvec3(v[0], v[1], v[2]);
      }
    }
    const json& channels = member(d, "channels", where);
    if (!channels.is_array())
      fail(where + ".channels", "expected a list");
    bool anyUnknown = false;
    if (d.contains("regions")) {
      const json& regions = d["regions"];
      if (!regions.is_array())
        fail(where + ".regions", "expected a list");
      for (std::size_t i = 0; i < regions.size(); ++i)
        ds.regions.push_back(region(regions[i], where + ".regions[" + std::to_string(i) + "]"));
    }
    bool anyLooks = false;
    for (std::size_t c = 0; c < channels.size(); ++c) {
      ChannelSettings settings;
      json rest;
      const std::string at = where + ".channels[" + std::to_string(c) + "]";
      std::vector<RegionLook> looks;
      try {
        if (channels[c].is_object() && channels[c].contains("regions")) {
          looks = regionLooks(channels[c]["regions"], at + ".regions", ds.regions.size());
          json object = channels[c];
          object.erase("regions");
          rest = settingsjson::readSettings(channelSettingsSchema(), object, settings, at);
        } else {
          rest = settingsjson::readSettings(channelSettingsSchema(), channels[c], settings, at);
        }
      } catch (const Error& e) {
        if (e.code() == ErrorCode::Inconsistent)
          throw;
        throw Error(ErrorCode::Inconsistent, file_, e.what());
      }
      if (!settings.levelsPerTimePoint && !(settings.rangeMax > settings.rangeMin)) {
        const std::string relation =
            settings.rangeMax == settings.rangeMin ? " equals range_min" : " is below range_min ";
        fail(at, "range_max " + number(settings.rangeMax) + relation +
                     (settings.rangeMax == settings.rangeMin ? "" : number(settings.rangeMin)) +
                     "; set range_max above range_min");
      }
      if (settings.cull != CullMode::None && settings.cullRegion >= ds.regions.size()) {
        fail(at + ".cull_region", "region " + std::to_string(settings.cullRegion) +
                                      " does not exist (the dataset has " +
                                      std::to_string(ds.regions.size()) + ")");
      }
      anyLooks = anyLooks || !looks.empty();
      ds.regionLooks.push_back(std::move(looks));
      ds.channels.push_back(settings);
      ds.channelUnknown.push_back(jsonToUnknown(rest));
      anyUnknown = anyUnknown || !rest.empty();
    }
    if (!anyUnknown)
      ds.channelUnknown.clear();
    if (!anyLooks)
      ds.regionLooks.clear();
    ds.unknown = jsonToUnknown(
        othersThan(d, {"name", "paths", "files_are_channels", "spacing", "unit", "series", "level",
                       "frame", "placement", "channels", "regions"}));
    return ds;
  }

  ProjectRegion region(const json& r, const std::string& where) const {
    if (!r.is_object())
      fail(where, "expected { \"mesh\": N } or { \"labels\": path, \"label\": value }");
    ProjectRegion region;
    if (r.contains("name"))
      region.name = get<std::string>(r["name"], where + ".name", "text");
    if (r.contains("mesh") == r.contains("labels"))
      fail(where, "a region is made from either a mesh or a label volume");
    if (r.contains("mesh")) {
      region.source.mesh = get<std::size_t>(r["mesh"], where + ".mesh", "a mesh index");
    } else {
      region.source.labels = resolveMesh(r["labels"], where + ".labels");
      if (r.contains("label"))
        region.source.label =
            get<std::uint32_t>(r["label"], where + ".label", "a label value (0: every one)");
    }
    region.unknown = jsonToUnknown(othersThan(r, {"name", "mesh", "labels", "label"}));
    return region;
  }

  std::vector<RegionLook> regionLooks(const json& list, const std::string& where,
                                      std::size_t regions) const {
    if (!list.is_array())
      fail(where, "expected a list of { \"region\": N, \"settings\": { … } }");
    std::vector<RegionLook> looks;
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string at = where + "[" + std::to_string(i) + "]";
      if (!list[i].is_object())
        fail(at, "expected { \"region\": N, \"settings\": { … } }");
      RegionLook look;
      look.region =
          get<std::size_t>(member(list[i], "region", at), at + ".region", "a region index");
      if (look.region >= regions) {
        fail(at + ".region", "region " + std::to_string(look.region) +
                                 " does not exist (the dataset has " + std::to_string(regions) +
                                 ")");
      }
      if (list[i].contains("settings")) {
        try {
          look.settings = settingsjson::patchFromJson(channelSettingsSchema(), list[i]["settings"],
                                                      at + ".settings");
        } catch (const Error& e) {
          throw Error(ErrorCode::Inconsistent, file_, e.what());
        }
        for (const auto& [key, value] : look.settings.values) {
          if (key == "cull" || key == "cull_region")
            fail(at + ".settings." + key, "culling is the channel's, not a region's");
        }
      }
      looks.push_back(std::move(look));
    }
    return looks;
  }

  // A mesh file's path: the first place it is found (relative to the
  // project, as stored, beside the project), or as stored; a missing mesh
  // is noted when the scene loads it.
  std::string resolveMesh(const json& entry, const std::string& where) const {
    std::string stored;
    for (const fs::path& c : candidates(entry, where, stored)) {
      std::error_code ec;
      if (fs::exists(c, ec))
        return c.string();
    }
    return stored;
  }

  ProjectMesh mesh(const json& m, std::size_t index) const {
    const std::string where = "meshes[" + std::to_string(index) + "]";
    if (!m.is_object())
      fail(where, "is not an object");
    ProjectMesh mesh;
    if (m.contains("name"))
      mesh.name = get<std::string>(m["name"], where + ".name", "text");
    const json& source = member(m, "source", where);
    if (!source.is_object())
      fail(where + ".source", "expected { \"path\": …, \"part\": … } or { \"shape\": … }");
    if (source.contains("shape")) {
      const std::string shape =
          get<std::string>(source["shape"], where + ".source.shape", "box, ellipsoid or cylinder");
      const auto& names = shapeNames();
      const auto it = std::find(names.begin(), names.end(), shape);
      if (it == names.end())
        fail(where + ".source.shape", "'" + shape + "' is not box, ellipsoid or cylinder");
      mesh.source.shape = static_cast<ShapeKind>(it - names.begin());
      if (source.contains("size")) {
        const auto v =
            get<std::vector<double>>(source["size"], where + ".source.size", "[x, y, z]");
        if (v.size() != 3 || !(v[0] > 0 && v[1] > 0 && v[2] > 0) ||
            !std::isfinite(v[0] + v[1] + v[2]))
          fail(where + ".source.size", "expected three positive numbers");
        mesh.source.size =
            glm::vec3(static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2]));
      }
    } else {
      mesh.source.path =
          resolveMesh(member(source, "path", where + ".source"), where + ".source.path");
      if (source.contains("part"))
        mesh.source.part = get<std::string>(source["part"], where + ".source.part", "text");
    }
    json rest;
    try {
      rest = settingsjson::readSettings(meshSettingsSchema(), othersThan(m, {"name", "source"}),
                                        mesh.settings, where);
    } catch (const Error& e) {
      throw Error(ErrorCode::Inconsistent, file_, e.what());
    }
    mesh.unknown = jsonToUnknown(rest);
    return mesh;
  }

  ProjectView view(const json& v, std::size_t index, std::size_t datasets,
                   std::size_t meshes) const {
    const std::string where = "views[" + std::to_string(index) + "]";
    if (!v.is_object())
      fail(where, "is not an object");
    ProjectView view;
    if (v.contains("meshes")) {
      view.meshes =
          get<std::vector<std::size_t>>(v["meshes"], where + ".meshes", "a list of mesh indices");
      for (std::size_t m : view.meshes) {
        if (m >= meshes)
          fail(where + ".meshes", "mesh " + std::to_string(m) + " does not exist");
      }
    }
    if (v.contains("datasets")) {
      view.datasets = get<std::vector<std::size_t>>(v["datasets"], where + ".datasets",
                                                    "a list of dataset indices");
      for (std::size_t d : view.datasets) {
        if (d >= datasets)
          fail(where + ".datasets", "dataset " + std::to_string(d) + " does not exist");
      }
    }
    if (!v.contains("datasets") && view.meshes.empty()) {
      fail(where + " (View " + std::to_string(index + 1) + ")",
           "shows no dataset: list the datasets it shows in \"datasets\"");
    }
    if (v.contains("synchronized"))
      view.synchronized = get<bool>(v["synchronized"], where + ".synchronized", "true or false");
    json settings = othersThan(v, {"datasets", "meshes", "synchronized"});
    json rest;
    try {
      rest = settingsjson::readSettings(viewSettingsSchema(), settings, view.settings, where);
    } catch (const Error& e) {
      throw Error(ErrorCode::Inconsistent, file_, e.what());
    }
    view.unknown = jsonToUnknown(rest);
    return view;
  }

 private:
  fs::path file_;
};

}  // namespace

OpenedProject parseProject(const std::string& text, const fs::path& file) {
  json doc = parseJsonText<json>(text, file);
  ProjectReader r(file);
  if (!doc.is_object() || !doc.contains("format") || doc["format"] != kFormatName)
    throw Error(ErrorCode::UnknownFormat, file,
                "not a fluxel project (no \"format\": \"fluxel-project\")");
  const int version = r.get<int>(r.member(doc, "version", "the file"), "version", "a number");
  if (version < 1)
    r.fail("version", "must be 1 or more");
  OpenedProject out;
  for (int v = version; v < kProjectFormatVersion; ++v)
    migrations()[static_cast<std::size_t>(v - 1)](doc);
  if (version > kProjectFormatVersion) {
    out.notes.push_back("written by a newer fluxel (format version " + std::to_string(version) +
                        "); settings this version does not know are kept as they are");
  }

  Project& p = out.project;
  if (doc.contains("datasets")) {
    if (!doc["datasets"].is_array())
      r.fail("datasets", "expected a list");
    for (std::size_t i = 0; i < doc["datasets"].size(); ++i)
      p.datasets.push_back(r.dataset(doc["datasets"][i], i, out));
  }
  if (doc.contains("meshes")) {
    if (!doc["meshes"].is_array())
      r.fail("meshes", "expected a list");
    for (std::size_t i = 0; i < doc["meshes"].size(); ++i)
      p.meshes.push_back(r.mesh(doc["meshes"][i], i));
  }
  for (std::size_t d = 0; d < p.datasets.size(); ++d) {
    for (std::size_t i = 0; i < p.datasets[d].regions.size(); ++i) {
      const RegionSource& source = p.datasets[d].regions[i].source;
      if (source.mesh && *source.mesh >= p.meshes.size()) {
        r.fail("datasets[" + std::to_string(d) + "].regions[" + std::to_string(i) + "].mesh",
               "mesh " + std::to_string(*source.mesh) + " does not exist");
      }
    }
  }
  if (doc.contains("views")) {
    if (!doc["views"].is_array())
      r.fail("views", "expected a list");
    for (std::size_t i = 0; i < doc["views"].size(); ++i)
      p.views.push_back(r.view(doc["views"][i], i, p.datasets.size(), p.meshes.size()));
  }
  if (doc.contains("layout")) {
    const std::string layout = r.get<std::string>(doc["layout"], "layout", "\"1\", \"2\" or \"4\"");
    const auto& names = layoutNames();
    bool found = false;
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i] == layout) {
        p.layout = static_cast<ViewLayout>(i);
        found = true;
      }
    }
    if (!found)
      r.fail("layout", "'" + layout + "' is not 1, 2 or 4");
  }
  json syncRest = json::object();
  if (doc.contains("sync")) {
    const json& s = doc["sync"];
    if (!s.is_object())
      r.fail("sync", "expected an object");
    if (s.contains("rotation"))
      p.sync.rotation = r.get<bool>(s["rotation"], "sync.rotation", "true or false");
    if (s.contains("zoom"))
      p.sync.zoom = r.get<bool>(s["zoom"], "sync.zoom", "true or false");
    if (s.contains("pan"))
      p.sync.pan = r.get<bool>(s["pan"], "sync.pan", "true or false");
  }
  if (doc.contains("movie")) {
    try {
      p.movie = movieFromJson(doc["movie"], "movie");
    } catch (const Error& e) {
      throw Error(ErrorCode::Inconsistent, file, e.what());
    }
  }
  p.unknown = jsonToUnknown(othersThan(
      doc, {"format", "version", "datasets", "meshes", "views", "layout", "sync", "movie"}));
  return out;
}

OpenedProject readProject(const fs::path& file) {
  return parseProject(readTextFile(file, kMaxProjectBytes, "project file"), file);
}

std::string formatProject(const Project& p, const fs::path& file) {
  const fs::path base = fs::absolute(file).parent_path();
  json doc = json::object();
  doc["format"] = kFormatName;
  doc["version"] = kProjectFormatVersion;
  json datasets = json::array();
  for (const ProjectDataset& ds : p.datasets) {
    json d = json::object();
    d["name"] = ds.name;
    json paths = json::array();
    for (const std::string& path : ds.source.paths) {
      const fs::path absolute = fs::absolute(path).lexically_normal();
      paths.push_back({{"relative", absolute.lexically_relative(base).string()},
                       {"absolute", absolute.string()}});
    }
    d["paths"] = paths;
    d["files_are_channels"] = ds.source.filesAreChannels;
    if (ds.source.spacing) {
      d["spacing"] = {ds.source.spacing->x, ds.source.spacing->y, ds.source.spacing->z};
    }
    if (ds.source.unit)
      d["unit"] = *ds.source.unit;
    if (ds.source.series)
      d["series"] = *ds.source.series;
    if (ds.source.level)
      d["level"] = *ds.source.level;
    d["frame"] = ds.frame;
    if (ds.placement != Placement{}) {
      d["placement"] = {
          {"offset", {ds.placement.offset.x, ds.placement.offset.y, ds.placement.offset.z}},
          {"rotation",
           {ds.placement.rotation.x, ds.placement.rotation.y, ds.placement.rotation.z}}};
    }
    json channels = json::array();
    for (std::size_t c = 0; c < ds.channels.size(); ++c) {
      json object = json::object();
      settingsjson::writeSettings(channelSettingsSchema(), ds.channels[c], object);
      if (!regionLooks(ds, c).empty()) {
        json looks = json::array();
        for (const RegionLook& look : regionLooks(ds, c))
          looks.push_back(
              {{"region", look.region}, {"settings", settingsjson::patchToJson(look.settings)}});
        object["regions"] = looks;
      }
      if (c < ds.channelUnknown.size())
        mergeUnknown(object, ds.channelUnknown[c]);
      channels.push_back(object);
    }
    d["channels"] = channels;
    if (!ds.regions.empty()) {
      json regions = json::array();
      for (const ProjectRegion& r : ds.regions) {
        json object = json::object();
        object["name"] = r.name;
        if (r.source.mesh) {
          object["mesh"] = *r.source.mesh;
        } else {
          const fs::path absolute = fs::absolute(r.source.labels).lexically_normal();
          object["labels"] = {{"relative", absolute.lexically_relative(base).string()},
                              {"absolute", absolute.string()}};
          object["label"] = r.source.label;
        }
        mergeUnknown(object, r.unknown);
        regions.push_back(object);
      }
      d["regions"] = regions;
    }
    mergeUnknown(d, ds.unknown);
    datasets.push_back(d);
  }
  doc["datasets"] = datasets;
  json meshes = json::array();
  for (const ProjectMesh& m : p.meshes) {
    json object = json::object();
    object["name"] = m.name;
    if (m.source.shape) {
      object["source"] = {{"shape", shapeNames()[static_cast<std::size_t>(*m.source.shape)]},
                          {"size", {m.source.size.x, m.source.size.y, m.source.size.z}}};
    } else {
      const fs::path absolute = fs::absolute(m.source.path).lexically_normal();
      object["source"] = {{"path",
                           {{"relative", absolute.lexically_relative(base).string()},
                            {"absolute", absolute.string()}}},
                          {"part", m.source.part}};
    }
    settingsjson::writeSettings(meshSettingsSchema(), m.settings, object);
    mergeUnknown(object, m.unknown);
    meshes.push_back(object);
  }
  doc["meshes"] = meshes;
  json views = json::array();
  for (const ProjectView& v : p.views) {
    json object = json::object();
    object["datasets"] = v.datasets;
    object["meshes"] = v.meshes;
    object["synchronized"] = v.synchronized;
    settingsjson::writeSettings(viewSettingsSchema(), v.settings, object);
    mergeUnknown(object, v.unknown);
    views.push_back(object);
  }
  doc["views"] = views;
  doc["layout"] = std::string(layoutNames()[static_cast<std::size_t>(p.layout)]);
  doc["sync"] = {{"rotation", p.sync.rotation}, {"zoom", p.sync.zoom}, {"pan", p.sync.pan}};
  if (p.movie)
    doc["movie"] = movieToJson(*p.movie);
  mergeUnknown(doc, p.unknown);
  return doc.dump(2) + "\n";
}

void writeProject(const Project& project, const fs::path& file) {
  writeTextFileAtomically(file, formatProject(project, file));
}

void relocateDataset(Project& project, std::size_t dataset, std::vector<std::string> paths) {
  if (dataset >= project.datasets.size())
    throw Error(ErrorCode::InvalidArgument, "no dataset " + std::to_string(dataset));
  if (paths.empty())
    throw Error(ErrorCode::InvalidArgument, "relocating a dataset needs at least one file");
  for (std::string& p : paths)
    p = fs::absolute(p).lexically_normal().string();
  project.datasets[dataset].source.paths = std::move(paths);
}

}  // namespace fluxel

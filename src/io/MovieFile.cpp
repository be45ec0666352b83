#include "io/MovieFile.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>

#include "core/Error.h"
#include "io/AtomicFile.h"
#include "io/JsonText.h"
#include "io/SettingsJson.h"

namespace fluxel {

namespace {

using json = nlohmann::ordered_json;

constexpr const char* kFormat = "fluxel-movie";
constexpr std::size_t kMaxMovieFileBytes = 16u << 20;

std::string easingName(Easing e) {
  return std::string(easingNames()[static_cast<std::size_t>(e)]);
}

class SpecReader {
 public:
  explicit SpecReader(std::string where) : where_(std::move(where)) {}

  [[noreturn]] void fail(const std::string& place, const std::string& why) const {
    throw Error(ErrorCode::InvalidArgument, where_ + ": " + place + ": " + why);
  }
  // Members other than `known` are refused, naming the first.
  void onlyKnown(const json& object, const std::string& place,
                 std::initializer_list<const char*> known) const {
    if (!object.is_object())
      fail(place, "expected an object, not " + object.dump());
    for (const auto& item : object.items()) {
      const std::string& key = item.key();
      if (std::find_if(known.begin(), known.end(), [&](const char* k) { return key == k; }) ==
          known.end()) {
        std::string names;
        for (const char* k : known)
          names += std::string(names.empty() ? "" : ", ") + k;
        fail(place.empty() ? key : place + "." + key, "unknown member (known: " + names + ")");
      }
    }
  }
  double number(const json& value, const std::string& place) const {
    if (!value.is_number() || !std::isfinite(value.get<double>()))
      fail(place, "expected a number, not " + value.dump());
    return value.get<double>();
  }
  std::size_t count(const json& value, const std::string& place, std::size_t max) const {
    const double v = number(value, place);
    if (v < 0.0 || v != std::floor(v) || v > static_cast<double>(max))
      fail(place,
           "expected a whole number from 0 to " + std::to_string(max) + ", not " + value.dump());
    return static_cast<std::size_t>(v);
  }
  std::string text(const json& value, const std::string& place) const {
    if (!value.is_string())
      fail(place, "expected a name, not " + value.dump());
    return value.get<std::string>();
  }
  Easing easing(const json& value, const std::string& place) const {
    const std::string name = text(value, place);
    const auto& names = easingNames();
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end())
      fail(place, "'" + name + "' is not linear, ease-in, ease-out or ease-in-out");
    return static_cast<Easing>(it - names.begin());
  }
  // {"N": {…}, …} as (N, patch) pairs.
  template <typename Owner>
  std::vector<std::pair<std::size_t, SettingsPatch>> indexed(
      const std::vector<Setting<Owner>>& schema, const json& object,
      const std::string& place) const {
    if (!object.is_object())
      fail(place, "expected an object of numbered settings, e.g. { \"0\": { \"alpha\": 0.5 } }");
    std::vector<std::pair<std::size_t, SettingsPatch>> out;
    for (const auto& [key, value] : object.items()) {
      const bool digits =
          !key.empty() && key.size() < 7 &&
          std::all_of(key.begin(), key.end(), [](char c) { return c >= '0' && c <= '9'; });
      if (!digits)
        fail(place + "." + key, "expected a number counted from 0");
      out.emplace_back(std::stoul(key), settingsjson::patchFromJson(
                                            schema, value, where_ + ": " + place + "." + key));
    }
    return out;
  }
  const std::string& where() const { return where_; }

 private:
  std::string where_;
};

}  // namespace

json movieToJson(const MovieSpec& spec) {
  json doc;
  doc["format"] = kFormat;
  doc["version"] = kMovieFormatVersion;
  doc["fps"] = spec.fps;
  doc["seconds"] = spec.seconds;
  if (spec.width > 0)
    doc["width"] = spec.width;
  if (spec.height > 0)
    doc["height"] = spec.height;
  if (spec.orbit) {
    const MovieOrbit& o = *spec.orbit;
    doc["orbit"] = {{"axis", std::string(1, static_cast<char>('x' + o.axis))},
                    {"frame", o.frame == OrbitFrame::Screen ? "screen" : "data"},
                    {"degrees", o.degrees},
                    {"timing", easingName(o.timing)}};
  }
  if (spec.time) {
    json t = {{"first", spec.time->first}};
    if (spec.time->last)
      t["last"] = *spec.time->last;
    t["per_second"] = spec.time->perSecond;
    doc["time"] = t;
  }
  json keys = json::array();
  for (const MovieKey& k : spec.keys) {
    json key = {{"time", k.time}, {"easing", easingName(k.easing)}};
    if (!k.view.empty())
      key["view"] = settingsjson::patchToJson(k.view);
    auto indexed = [](const std::vector<std::pair<std::size_t, SettingsPatch>>& patches) {
      json object = json::object();
      for (const auto& [n, patch] : patches)
        object[std::to_string(n)] = settingsjson::patchToJson(patch);
      return object;
    };
    if (!k.channels.empty())
      key["channels"] = indexed(k.channels);
    if (!k.meshes.empty())
      key["meshes"] = indexed(k.meshes);
    keys.push_back(key);
  }
  doc["keys"] = keys;
  doc["encoding"] = {{"quality", spec.encoding.quality},
                     {"bitrate_kbps", spec.encoding.bitrateKbps}};
  return doc;
}

MovieSpec movieFromJson(const json& doc, const std::string& where) {
  const SpecReader r(where);
  r.onlyKnown(doc, "",
              {"format", "version", "fps", "seconds", "width", "height", "orbit", "time", "keys",
               "encoding"});
  if (!doc.contains("format") || doc["format"] != kFormat)
    r.fail("format", std::string("expected \"") + kFormat + "\"");
  if (!doc.contains("version"))
    r.fail("version", "is missing");
  const std::size_t version = r.count(doc["version"], "version", 1000);
  if (version < 1)
    r.fail("version", "must be 1 or more");
  if (version > static_cast<std::size_t>(kMovieFormatVersion))
    r.fail("version", "written by a newer fluxel (movie format version " + std::to_string(version) +
                          "; this one reads up to " + std::to_string(kMovieFormatVersion) + ")");
  MovieSpec spec;
  if (doc.contains("fps"))
    spec.fps = r.number(doc["fps"], "fps");
  if (doc.contains("seconds"))
    spec.seconds = r.number(doc["seconds"], "seconds");
  if (doc.contains("width"))
    spec.width = r.count(doc["width"], "width", 16384);
  if (doc.contains("height"))
    spec.height = r.count(doc["height"], "height", 16384);
  if (doc.contains("orbit")) {
    const json& o = doc["orbit"];
    r.onlyKnown(o, "orbit", {"axis", "frame", "degrees", "timing"});
    MovieOrbit orbit;
    if (o.contains("axis")) {
      const std::string axis = r.text(o["axis"], "orbit.axis");
      if (axis != "x" && axis != "y" && axis != "z")
        r.fail("orbit.axis", "'" + axis + "' is not x, y or z");
      orbit.axis = axis[0] - 'x';
    }
    if (o.contains("frame")) {
      const std::string frame = r.text(o["frame"], "orbit.frame");
      if (frame != "screen" && frame != "data")
        r.fail("orbit.frame", "'" + frame + "' is not screen or data");
      orbit.frame = frame == "screen" ? OrbitFrame::Screen : OrbitFrame::Data;
    }
    if (o.contains("degrees"))
      orbit.degrees = r.number(o["degrees"], "orbit.degrees");
    if (o.contains("timing"))
      orbit.timing = r.easing(o["timing"], "orbit.timing");
    spec.orbit = orbit;
  }
  if (doc.contains("time")) {
    const json& t = doc["time"];
    r.onlyKnown(t, "time", {"first", "last", "per_second"});
    MovieTimeline time;
    if (t.contains("first"))
      time.first = r.count(t["first"], "time.first", 1u << 30);
    if (t.contains("last") && !t["last"].is_null())
      time.last = r.count(t["last"], "time.last", 1u << 30);
    if (t.contains("per_second"))
      time.perSecond = r.number(t["per_second"], "time.per_second");
    spec.time = time;
  }
  if (doc.contains("keys")) {
    const json& keys = doc["keys"];
    if (!keys.is_array())
      r.fail("keys", "expected a list of keyframes");
    for (std::size_t i = 0; i < keys.size(); ++i) {
      const std::string place = "keys[" + std::to_string(i) + "]";
      const json& k = keys[i];
      r.onlyKnown(k, place, {"time", "easing", "view", "channels", "meshes"});
      MovieKey key;
      if (!k.contains("time"))
        r.fail(place + ".time", "is missing");
      key.time = r.number(k["time"], place + ".time");
      if (k.contains("easing"))
        key.easing = r.easing(k["easing"], place + ".easing");
      if (k.contains("view"))
        key.view = settingsjson::patchFromJson(viewSettingsSchema(), k["view"],
                                               where + ": " + place + ".view");
      if (k.contains("channels"))
        key.channels = r.indexed(channelSettingsSchema(), k["channels"], place + ".channels");
      if (k.contains("meshes"))
        key.meshes = r.indexed(meshSettingsSchema(), k["meshes"], place + ".meshes");
      spec.keys.push_back(std::move(key));
    }
  }
  if (doc.contains("encoding")) {
    const json& e = doc["encoding"];
    r.onlyKnown(e, "encoding", {"quality", "bitrate_kbps"});
    if (e.contains("quality"))
      spec.encoding.quality = r.number(e["quality"], "encoding.quality");
    if (e.contains("bitrate_kbps"))
      spec.encoding.bitrateKbps = r.number(e["bitrate_kbps"], "encoding.bitrate_kbps");
  }
  try {
    normalizeMovie(spec);
  } catch (const Error& e) {
    throw Error(ErrorCode::InvalidArgument, where + ": " + e.what());
  }
  return spec;
}

MovieSpec readMovieFile(const std::filesystem::path& file) {
  const std::string text = readTextFile(file, kMaxMovieFileBytes, "movie file");
  return movieFromJson(parseJsonText<json>(text, file), file.string());
}

void writeMovieFile(const MovieSpec& spec, const std::filesystem::path& file) {
  writeTextFileAtomically(file, movieToJson(spec).dump(2) + "\n");
}

}  // namespace fluxel

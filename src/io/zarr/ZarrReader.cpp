// OME-Zarr (NGFF 0.1 to 0.5; Zarr v2 and v3) reader.
//
// A store is a folder. What it holds decides what is read:
// - an image: a group whose attributes (v0.5: under "ome") hold
//   "multiscales". Its first multiscale is read: the axes (names, types and
//   units; before 0.3 taken as t, c, z, y, x), each level's array and its
//   coordinateTransformations, and "omero" channels (label, colour, window
//   as the display range).
// - the bioformats2raw layout: a root with "bioformats2raw.layout", one
//   image per series, listed by OME/.zattrs "series" or numbered 0, 1, …,
//   named by OME/METADATA.ome.xml.
// - a plate: every field of every well is a series ("B/3, field 0").
// - a bare Zarr array: its dimensions, the last ones x, y, z, read as
//   (z, y, x), (c, z, y, x) or (t, c, z, y, x), or by v3's dimension_names.
// Spacing is each level's scale along x, y, z, converted to µm where the
// unit is a length (nanometre, millimetre, …). The level is chosen by
// ReadOptions::level, else the finest that fits the memory limit. Axes
// other than t, c, z, y and x must have one element. Time series stream
// one time point at a time.

#include <pugixml.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>

#include <nlohmann/json.hpp>

#include "core/Error.h"
#include "io/MemoryBudget.h"
#include "io/Readers.h"
#include "io/zarr/ZarrArray.h"

namespace fluxel {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

bool present(const fs::path& p) {
  std::error_code ec;
  return fs::exists(p, ec);
}

// A node's attributes: v2's .zattrs, v3's zarr.json "attributes"; OME's
// keys unwrapped from v0.5's "ome". Empty when it has none.
json attributesOf(const fs::path& node) {
  json attrs = json::object();
  if (present(node / ".zattrs")) {
    attrs = zarr::readJson(node / ".zattrs");
  } else if (present(node / "zarr.json")) {
    const json meta = zarr::readJson(node / "zarr.json");
    attrs = meta.value("attributes", json::object());
  }
  if (!attrs.is_object())
    throw Error(ErrorCode::Corrupt, node, "the Zarr attributes are not a JSON object");
  if (attrs.contains("ome") && attrs["ome"].is_object()) {
    json ome = attrs["ome"];
    for (auto it = attrs.begin(); it != attrs.end(); ++it) {
      if (it.key() != "ome" && !ome.contains(it.key()))
        ome[it.key()] = it.value();
    }
    return ome;
  }
  return attrs;
}

bool isArray(const fs::path& node) {
  if (present(node / ".zarray"))
    return true;
  if (!present(node / "zarr.json"))
    return false;
  return zarr::readJson(node / "zarr.json").value("node_type", std::string()) == "array";
}

// A length unit of NGFF (UDUNITS-2 names) as µm per unit; nullopt for
// others (kept as they are).
std::optional<double> micrometresPer(const std::string& unit) {
  static const std::map<std::string, double> units = {
      {"angstrom", 1e-4},  {"nanometer", 1e-3}, {"nanometre", 1e-3}, {"micrometer", 1.0},
      {"micrometre", 1.0}, {"micron", 1.0},     {"µm", 1.0},         {"um", 1.0},
      {"millimeter", 1e3}, {"millimetre", 1e3}, {"centimeter", 1e4}, {"meter", 1e6},
      {"metre", 1e6},      {"nm", 1e-3},        {"mm", 1e3},
  };
  const auto it = units.find(unit);
  if (it == units.end())
    return std::nullopt;
  return it->second;
}

struct Axis {
  std::string name, type, unit;
};

// One image of a store: where its levels are and what its metadata say.
struct Image {
  fs::path group;  // the image's group, or the bare array
  std::string name;
  std::vector<Axis> axes;
  std::vector<fs::path> levels;             // arrays, finest first
  std::vector<std::vector<double>> scales;  // per level, per axis
  std::vector<ChannelInfo> omero;
  bool bare = false;
};

std::vector<double> scaleOf(const json& transforms, std::size_t axes, const fs::path& file) {
  std::vector<double> scale(axes, 1.0);
  if (!transforms.is_array())
    return scale;
  for (const json& t : transforms) {
    if (t.value("type", std::string()) != "scale" || !t.contains("scale"))
      continue;
    const json& s = t["scale"];
    if (!s.is_array() || s.size() != axes)
      throw Error(ErrorCode::Inconsistent, file,
                  "a scale transformation has " + std::to_string(s.is_array() ? s.size() : 0) +
                      " values for " + std::to_string(axes) + " axes");
    for (std::size_t a = 0; a < axes; ++a) {
      if (!s[a].is_number() || !(s[a].get<double>() > 0))
        throw Error(ErrorCode::Corrupt, file, "a scale holds " + s[a].dump() + ", not a size");
      scale[a] *= s[a].get<double>();
    }
  }
  return scale;
}

glm::vec3 hexColour(const std::string& hex) {
  const unsigned long v = std::stoul(hex, nullptr, 16);
  return {static_cast<float>((v >> 16) & 0xFF) / 255.0f,
          static_cast<float>((v >> 8) & 0xFF) / 255.0f, static_cast<float>(v & 0xFF) / 255.0f};
}

std::vector<ChannelInfo> omeroChannels(const json& attrs) {
  std::vector<ChannelInfo> out;
  if (!attrs.contains("omero") || !attrs["omero"].is_object())
    return out;
  const json channels = attrs["omero"].value("channels", json::array());
  if (!channels.is_array())
    return out;
  for (const json& c : channels) {
    ChannelInfo info;
    if (!c.is_object()) {
      out.push_back(info);
      continue;
    }
    info.name = c.value("label", std::string());
    const std::string colour = c.value("color", std::string());
    if (colour.size() == 6 &&
        colour.find_first_not_of("0123456789abcdefABCDEF") == std::string::npos)
      info.color = hexColour(colour);
    if (c.contains("window") && c["window"].is_object()) {
      const json& w = c["window"];
      if (w.contains("start") && w.contains("end") && w["start"].is_number() &&
          w["end"].is_number() && w["end"].get<double>() > w["start"].get<double>())
        info.displayRange = glm::dvec2(w["start"].get<double>(), w["end"].get<double>());
    }
    out.push_back(info);
  }
  return out;
}

Image imageAt(const fs::path& group, std::string name) {
  Image image;
  image.group = group;
  image.name = std::move(name);
  const json attrs = attributesOf(group);
  const json multiscales = attrs.value("multiscales", json());
  if (!multiscales.is_array() || multiscales.empty() || !multiscales[0].is_object())
    throw Error(ErrorCode::Corrupt, group, "\"multiscales\" holds no multiscale image");
  const json& m = multiscales[0];
  if (image.name.empty())
    image.name = m.value("name", std::string());
  const json axes = m.value("axes", json());
  if (axes.is_array()) {
    for (const json& a : axes) {
      if (a.is_string()) {
        image.axes.push_back({a.get<std::string>(), "", ""});
      } else if (a.is_object()) {
        image.axes.push_back({a.value("name", std::string()), a.value("type", std::string()),
                              a.value("unit", std::string())});
      } else {
        throw Error(ErrorCode::Corrupt, group, "an axis of \"multiscales\" is " + a.dump());
      }
    }
  } else {
    for (const char* n : {"t", "c", "z", "y", "x"})
      image.axes.push_back({n, "", ""});  // NGFF 0.1 and 0.2: always five
  }
  const json datasets = m.value("datasets", json());
  if (!datasets.is_array() || datasets.empty())
    throw Error(ErrorCode::Corrupt, group, "the multiscale image lists no datasets (levels)");
  const std::vector<double> common =
      scaleOf(m.value("coordinateTransformations", json()), image.axes.size(), group);
  for (const json& d : datasets) {
    const std::string path = d.is_object() ? d.value("path", std::string()) : std::string();
    if (path.empty() || path.find("..") != std::string::npos)
      throw Error(ErrorCode::Corrupt, group, "a level of the multiscale image has no valid path");
    image.levels.push_back(group / path);
    std::vector<double> scale =
        scaleOf(d.value("coordinateTransformations", json()), image.axes.size(), group);
    for (std::size_t a = 0; a < scale.size(); ++a)
      scale[a] *= common[a];
    image.scales.push_back(scale);
  }
  image.omero = omeroChannels(attrs);
  return image;
}

// A bare array's axes: v3's dimension names, else the last ones x, y, z, c, t.
Image bareImage(const fs::path& array) {
  const zarr::ZarrArray a = zarr::ZarrArray::open(array);
  Image image;
  image.group = array;
  image.name = array.filename().string();
  image.bare = true;
  const std::size_t n = a.shape().size();
  const std::vector<std::string>& names = a.dimensionNames();
  static const char* order[] = {"x", "y", "z", "c", "t"};
  if (n > 5)
    throw Error(ErrorCode::Unsupported, array,
                "the array has " + std::to_string(n) + " dimensions; a volume has at most five");
  for (std::size_t d = 0; d < n; ++d) {
    const bool named = names.size() == n && !names[d].empty();
    image.axes.push_back({named ? names[d] : order[n - 1 - d], "", ""});
  }
  image.levels.push_back(array);
  image.scales.push_back(std::vector<double>(n, 1.0));
  return image;
}

// The names bioformats2raw gave its series, from OME/METADATA.ome.xml.
std::vector<std::string> omeImageNames(const fs::path& root) {
  std::vector<std::string> names;
  pugi::xml_document doc;
  if (!doc.load_file((root / "OME" / "METADATA.ome.xml").c_str()))
    return names;
  for (const pugi::xml_node image : doc.child("OME").children("Image"))
    names.emplace_back(image.attribute("Name").as_string(""));
  return names;
}

std::vector<Image> findImages(const fs::path& store);

// The images of a store; a member of the wrong kind in its metadata is an
// Error naming the store.
std::vector<Image> imagesOf(const fs::path& store) {
  try {
    return findImages(store);
  } catch (const json::exception& e) {
    throw Error(ErrorCode::Corrupt, store,
                std::string("the OME-Zarr metadata hold a member of the wrong kind: ") + e.what());
  }
}

std::vector<Image> findImages(const fs::path& store) {
  if (isArray(store))
    return {bareImage(store)};
  const json attrs = attributesOf(store);
  if (attrs.contains("multiscales"))
    return {imageAt(store, "")};
  std::vector<Image> images;
  if (attrs.contains("bioformats2raw.layout")) {
    std::vector<std::string> paths;
    const fs::path listing = store / "OME";
    const json ome = present(listing) ? attributesOf(listing) : json::object();
    if (ome.contains("series") && ome["series"].is_array()) {
      for (const json& s : ome["series"]) {
        if (s.is_string())
          paths.push_back(s.get<std::string>());
      }
    } else {
      for (std::size_t i = 0; present(store / std::to_string(i)); ++i)
        paths.push_back(std::to_string(i));
    }
    const std::vector<std::string> names = omeImageNames(store);
    for (std::size_t i = 0; i < paths.size(); ++i) {
      if (paths[i].find("..") != std::string::npos)
        throw Error(ErrorCode::Corrupt, listing, "a series path leaves the store");
      images.push_back(imageAt(store / paths[i], i < names.size() ? names[i] : paths[i]));
    }
  } else if (attrs.contains("plate") && attrs["plate"].is_object()) {
    const json wells = attrs["plate"].value("wells", json::array());
    for (const json& w : wells) {
      const std::string path = w.is_object() ? w.value("path", std::string()) : std::string();
      if (path.empty() || path.find("..") != std::string::npos)
        throw Error(ErrorCode::Corrupt, store, "a well of the plate has no valid path");
      const json well = attributesOf(store / path);
      const json fields = well.contains("well") && well["well"].is_object()
                              ? well["well"].value("images", json::array())
                              : json::array();
      for (const json& f : fields) {
        const std::string field = f.is_object() ? f.value("path", std::string()) : std::string();
        if (field.empty() || field.find("..") != std::string::npos)
          throw Error(ErrorCode::Corrupt, store / path, "a field of the well has no valid path");
        images.push_back(imageAt(store / path / field, path + ", field " + field));
      }
    }
  }
  if (images.empty())
    throw Error(ErrorCode::UnknownFormat, store,
                "is a Zarr group without an OME-Zarr image (no multiscales, series or plate)");
  return images;
}

// Where t, c, z, y and x are among an image's axes.
struct AxisMap {
  std::optional<std::size_t> t, c, z, y, x;
};

AxisMap mapAxes(const Image& image, const zarr::ZarrArray& array) {
  AxisMap m;
  if (image.axes.size() != array.shape().size())
    throw Error(ErrorCode::Inconsistent, array.folder(),
                "the array has " + std::to_string(array.shape().size()) +
                    " dimensions but the image names " + std::to_string(image.axes.size()) +
                    " axes");
  for (std::size_t a = 0; a < image.axes.size(); ++a) {
    std::string n = image.axes[a].name;
    std::transform(n.begin(), n.end(), n.begin(),
                   [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
    const std::string& type = image.axes[a].type;
    std::optional<std::size_t>* slot = nullptr;
    if (n == "x")
      slot = &m.x;
    else if (n == "y")
      slot = &m.y;
    else if (n == "z")
      slot = &m.z;
    else if (n == "c" || type == "channel")
      slot = &m.c;
    else if (n == "t" || type == "time")
      slot = &m.t;
    if (slot && !*slot) {
      *slot = a;
    } else if (array.shape()[a] != 1) {
      throw Error(ErrorCode::Unsupported, array.folder(),
                  "the axis \"" + image.axes[a].name + "\" (" + std::to_string(array.shape()[a]) +
                      " elements) is none of t, c, z, y, x; this version reads those");
    }
  }
  if (!m.x || !m.y)
    throw Error(ErrorCode::Unsupported, array.folder(), "the image has no x and y axes");
  return m;
}

// One level of an image opened: the array, its axes and what they give.
struct Level {
  zarr::ZarrArray array;
  AxisMap axes;
  Extent extent;
  std::size_t channels = 1, frames = 1;
  glm::dvec3 spacing{1.0};
  std::string unit;
  // The array's axes run z, y, x (slowest to fastest), as voxels are held.
  bool zyx() const { return (!axes.z || *axes.z < *axes.y) && *axes.y < *axes.x; }
};

Level openLevel(const Image& image, std::size_t level) {
  Level l{zarr::ZarrArray::open(image.levels.at(level)), {}, {}, 1, 1, {}, {}};
  l.axes = mapAxes(image, l.array);
  const auto& shape = l.array.shape();
  const auto size = [&](const std::optional<std::size_t>& a) {
    return a ? static_cast<std::size_t>(shape[*a]) : std::size_t{1};
  };
  l.extent = {size(l.axes.x), size(l.axes.y), size(l.axes.z)};
  l.channels = size(l.axes.c);
  l.frames = size(l.axes.t);
  const std::vector<double>& scale = image.scales.at(level);
  const std::optional<std::size_t> spatial[3] = {l.axes.x, l.axes.y, l.axes.z};
  std::string unit;
  for (int a = 0; a < 3; ++a) {
    if (!spatial[a])
      continue;
    double s = scale[*spatial[a]];
    const std::string& u = image.axes[*spatial[a]].unit;
    if (const auto per = micrometresPer(u)) {
      s *= *per;
      unit = "µm";
    } else if (!u.empty() && unit.empty()) {
      unit = u;
    }
    l.spacing[a] = s;
  }
  l.unit = unit;
  // A dataset lists every channel's volume at every time point.
  constexpr std::size_t kMaxVolumes = std::size_t{1} << 24;
  if (l.channels > kMaxVolumes || l.frames > kMaxVolumes || l.channels * l.frames > kMaxVolumes)
    throw Error(ErrorCode::TooLarge, l.array.folder(),
                std::to_string(l.channels) + " channels × " + std::to_string(l.frames) +
                    " time points are more volumes than a dataset holds");
  return l;
}

std::vector<ChannelInfo> channelsOf(const Image& image, std::size_t count) {
  std::vector<ChannelInfo> channels(count);
  for (std::size_t c = 0; c < count && c < image.omero.size(); ++c)
    channels[c] = image.omero[c];
  return channels;
}

// The voxels of `box` of channel c at time point t, x fastest, into `out`.
void readRegion(const Level& l, std::size_t t, std::size_t c, const VoxelBox& box, unsigned threads,
                const std::function<bool(double)>& step, std::byte* out) {
  const VoxelType type = zarr::voxelTypeFor(l.array.element());
  const Extent extent = box.extent();
  std::vector<std::uint64_t> start(l.array.shape().size(), 0);
  std::vector<std::uint64_t> count(l.array.shape().size(), 1);
  if (l.axes.t)
    start[*l.axes.t] = t;
  if (l.axes.c)
    start[*l.axes.c] = c;
  start[*l.axes.x] = box.x0;
  start[*l.axes.y] = box.y0;
  count[*l.axes.x] = extent.x;
  count[*l.axes.y] = extent.y;
  if (l.axes.z) {
    start[*l.axes.z] = box.z0;
    count[*l.axes.z] = extent.z;
  }
  // The array's axis order need not be z, y, x: read the box in its own
  // order, then move the voxels to x fastest when it differs.
  if (l.zyx()) {
    l.array.readBox(start, count, type, out, threads, step);
    return;
  }
  const std::size_t b = bytesPerVoxel(type);
  std::vector<std::byte> raw(extent.voxelCount() * b);
  l.array.readBox(start, count, type, raw.data(), threads, step);
  // Strides of x, y, z in the box as read (C order over the array's axes).
  std::vector<std::size_t> stride(count.size(), 1);
  for (std::size_t d = count.size() - 1; d-- > 0;)
    stride[d] = stride[d + 1] * static_cast<std::size_t>(count[d + 1]);
  const std::size_t sx = stride[*l.axes.x], sy = stride[*l.axes.y],
                    sz = l.axes.z ? stride[*l.axes.z] : 0;
  for (std::size_t z = 0; z < extent.z; ++z)
    for (std::size_t y = 0; y < extent.y; ++y)
      for (std::size_t x = 0; x < extent.x; ++x)
        std::memcpy(out + ((z * extent.y + y) * extent.x + x) * b,
                    raw.data() + (x * sx + y * sy + z * sz) * b, b);
}

// The voxels of planes [z0, z1) of time point t, one volume per channel.
std::vector<Volume> readPlanes(const Level& l, std::size_t t, std::size_t z0, std::size_t z1,
                               unsigned threads, const std::function<bool(double)>& progress,
                               std::size_t done, std::size_t total) {
  const VoxelBox box{0, 0, z0, l.extent.x, l.extent.y, z1};
  std::vector<Volume> volumes;
  const VoxelType type = zarr::voxelTypeFor(l.array.element());
  for (std::size_t c = 0; c < l.channels; ++c) {
    Volume v = Volume::allocate(type, box.extent());
    std::function<bool(double)> step;
    if (progress) {
      step = [&, c](double f) {
        return progress((static_cast<double>(done + c) + f) / static_cast<double>(total));
      };
    }
    readRegion(l, t, c, box, threads, step, v.bytes().data());
    v.setSpacing(l.spacing);
    v.setUnit(l.unit);
    volumes.push_back(std::move(v));
  }
  return volumes;
}

// The voxels of time point t, one volume per channel.
std::vector<Volume> readTimePoint(const Level& l, std::size_t t, unsigned threads,
                                  const std::function<bool(double)>& progress, std::size_t done,
                                  std::size_t total) {
  return readPlanes(l, t, 0, l.extent.z, threads, progress, done, total);
}

class ZarrFrames final : public FrameSource {
 public:
  ZarrFrames(Level level, unsigned threads) : level_(std::move(level)), threads_(threads) {}
  std::vector<Volume> readFrame(std::size_t frame) const override {
    return readTimePoint(level_, frame, threads_, {}, 0, 1);
  }

 private:
  Level level_;
  unsigned threads_;
};

class ZarrSlabs final : public SlabSource {
 public:
  ZarrSlabs(Level level, unsigned threads) : level_(std::move(level)), threads_(threads) {}
  std::vector<Volume> readSlab(std::size_t frame, std::size_t z0, std::size_t z1) const override {
    if (frame >= level_.frames || z0 >= z1 || z1 > level_.extent.z)
      throw Error(ErrorCode::InvalidArgument, level_.array.folder(),
                  "planes " + std::to_string(z0) + " to " + std::to_string(z1) + " of time point " +
                      std::to_string(frame + 1) + " are outside the array");
    return readPlanes(level_, frame, z0, z1, threads_, {}, 0, 1);
  }

 private:
  Level level_;
  unsigned threads_;
};

// A pyramid read brick by brick: each level's chunks (their x, y and z
// extent) are its bricks.
class ZarrBricks final : public BrickSource {
 public:
  ZarrBricks(std::vector<Level> levels, std::string source)
      : levels_(std::move(levels)), source_(std::move(source)) {
    for (const Level& l : levels_) {
      BrickLevel b;
      b.extent = l.extent;
      b.spacing = l.spacing;
      const auto& chunks = l.array.chunks();
      const auto along = [&](const std::optional<std::size_t>& a) {
        return a ? static_cast<std::size_t>(chunks[*a]) : std::size_t{1};
      };
      b.brick = {along(l.axes.x), along(l.axes.y), along(l.axes.z)};
      info_.push_back(b);
    }
  }
  const std::vector<BrickLevel>& levels() const override { return info_; }
  std::size_t channels() const override { return levels_[0].channels; }
  std::size_t frames() const override { return levels_[0].frames; }
  VoxelType type() const override { return zarr::voxelTypeFor(levels_[0].array.element()); }
  const std::string& unit() const override { return levels_[0].unit; }
  const std::string& source() const override { return source_; }
  std::vector<std::byte> readBrick(const BrickKey& key) const override {
    if (key.level >= levels_.size() || key.frame >= frames() || key.channel >= channels())
      throw Error(ErrorCode::InvalidArgument, source_, describe(key) + " is not in the pyramid");
    const Level& l = levels_[key.level];
    const VoxelBox box = brickBox(key);
    if (box.empty())
      throw Error(ErrorCode::InvalidArgument, source_, describe(key) + " is not in the pyramid");
    try {
      // A brick that is one whole stored chunk, in z, y, x order and in
      // the type it is read as: the decoded chunk itself, not a copy.
      if (std::optional<std::vector<std::byte>> chunk = wholeChunk(l, key, box))
        return std::move(*chunk);
      std::vector<std::byte> out(box.extent().voxelCount() * bytesPerVoxel(type()));
      readRegion(l, key.frame, key.channel, box, 1, {}, out.data());
      return out;
    } catch (const Error& e) {
      throw Error(e.code(), e.path(), describe(key) + ": " + e.reason());
    }
  }

 private:
  static std::optional<std::vector<std::byte>> wholeChunk(const Level& l, const BrickKey& key,
                                                          const VoxelBox& box) {
    const zarr::ZarrArray& a = l.array;
    if (!zarr::readAsStored(a.element()) || !l.zyx())
      return std::nullopt;
    const auto& chunks = a.chunks();
    const Extent extent = box.extent();
    std::vector<std::uint64_t> index(chunks.size(), 0);
    for (std::size_t d = 0; d < chunks.size(); ++d) {
      std::size_t at = 0, size = 1;
      if (l.axes.t && d == *l.axes.t)
        at = key.frame;
      else if (l.axes.c && d == *l.axes.c)
        at = key.channel;
      else if (d == *l.axes.x)
        at = box.x0, size = extent.x;
      else if (d == *l.axes.y)
        at = box.y0, size = extent.y;
      else if (l.axes.z && d == *l.axes.z)
        at = box.z0, size = extent.z;
      if (chunks[d] != size || at % size != 0)
        return std::nullopt;
      index[d] = at / size;
    }
    std::vector<std::byte> chunk = a.readChunk(index);
    if (chunk.empty())  // not stored: the fill value, as the general path reads it
      return std::nullopt;
    return chunk;
  }

  std::vector<Level> levels_;
  std::vector<BrickLevel> info_;
  std::string source_;
};

std::vector<std::string> namesOf(const std::vector<Image>& images) {
  std::vector<std::string> names;
  for (const Image& i : images)
    names.push_back(i.name);
  return names;
}

// The level to read: asked for, or the finest whose voxels fit.
std::size_t levelFor(const fs::path& path, const Image& image, const ReadOptions& options) {
  std::vector<std::size_t> bytes, sides;
  for (std::size_t l = 0; l < image.levels.size(); ++l) {
    const zarr::ZarrArray a = zarr::ZarrArray::open(image.levels[l]);
    std::size_t n = bytesPerVoxel(zarr::voxelTypeFor(a.element()));
    const AxisMap axes = mapAxes(image, a);
    for (std::size_t d = 0; d < a.shape().size(); ++d) {
      std::size_t count = static_cast<std::size_t>(a.shape()[d]);
      if (axes.t && d == *axes.t && options.streamFrames)
        count = std::min<std::size_t>(count, 2);
      n = count != 0 && n > std::numeric_limits<std::size_t>::max() / count
              ? std::numeric_limits<std::size_t>::max()
              : n * count;
    }
    bytes.push_back(n);
    sides.push_back(static_cast<std::size_t>(std::max(a.shape()[*axes.x], a.shape()[*axes.y])));
  }
  return chooseLevel(path, options, bytes, sides);
}

class ZarrReader final : public Reader {
 public:
  std::string_view name() const override { return "ome-zarr"; }

  bool probe(const ProbeInput& input) const override {
    if (!input.isDirectory)
      return false;
    for (const char* marker : {".zattrs", ".zgroup", ".zarray", "zarr.json"}) {
      if (present(input.path / marker))
        return true;
    }
    return false;
  }

  std::vector<SeriesInfo> listSeries(const fs::path& path,
                                     const ReadOptions& options) const override {
    (void)options;
    std::vector<SeriesInfo> out;
    for (const Image& image : imagesOf(path)) {
      SeriesInfo s;
      s.name = image.name;
      for (std::size_t l = 0; l < image.levels.size(); ++l) {
        const Level level = openLevel(image, l);
        s.levels.push_back(level.extent);
        if (l > 0)
          continue;
        s.extent = level.extent;
        s.frames = level.frames;
        s.type = zarr::voxelTypeFor(level.array.element());
        s.spacing = level.spacing;
        s.unit = level.unit;
        s.channels = channelsOf(image, level.channels);
        if (s.type == VoxelType::Float32 && level.array.element() != zarr::Element::Float32)
          s.notes.push_back(std::string("the ") + std::string(toString(level.array.element())) +
                            " voxels are read as float32");
        s.notes.push_back("chunks " + level.array.codecName() + ", Zarr v" +
                          std::to_string(level.array.zarrFormat()));
      }
      out.push_back(std::move(s));
    }
    return out;
  }

  Dataset read(const fs::path& path, const ReadOptions& options) const override {
    const std::vector<Image> images = imagesOf(path);
    const std::size_t index = chooseSeries(path, options, namesOf(images));
    const Image& image = images[index];
    const std::size_t levelIndex = levelFor(path, image, options);
    const Level level = openLevel(image, levelIndex);
    checkedByteCount(path,
                     {level.extent.x, level.extent.y, level.extent.z, level.channels, level.frames,
                      bytesPerVoxel(zarr::voxelTypeFor(level.array.element()))},
                     options);
    Dataset d(channelsOf(image, level.channels), level.frames);
    const std::size_t total = level.frames * level.channels;
    for (std::size_t t = 0; t < level.frames; ++t) {
      std::vector<Volume> volumes =
          readTimePoint(level, t, options.threads, options.progress, t * level.channels, total);
      for (std::size_t c = 0; c < volumes.size(); ++c)
        d.setVolume(c, t, std::move(volumes[c]));
    }
    finish(d, images, index);
    if (levelIndex > 0)
      d.setFinestSpacing(openLevel(image, 0).spacing);
    return d;
  }

  std::optional<Dataset> openStreamed(const fs::path& path, const ReadOptions& options,
                                      std::size_t budget) const override {
    const std::vector<Image> images = imagesOf(path);
    const std::size_t index = chooseSeries(path, options, namesOf(images));
    const Image& image = images[index];
    const std::size_t levelIndex = levelFor(path, image, options);
    Level level = openLevel(image, levelIndex);
    if (level.frames < 2)
      return std::nullopt;
    const VoxelType type = zarr::voxelTypeFor(level.array.element());
    checkedByteCount(
        path,
        {level.extent.x, level.extent.y, level.extent.z, level.channels, 2, bytesPerVoxel(type)},
        options);

    FrameShape shape{type, level.extent, level.spacing, level.unit, level.channels};
    std::vector<ChannelInfo> channels = channelsOf(image, level.channels);
    const std::size_t frames = level.frames;
    Dataset d =
        Dataset::streamed(std::move(channels), frames, shape,
                          std::make_shared<ZarrFrames>(std::move(level), options.threads), budget);
    finish(d, images, index);
    if (levelIndex > 0)
      d.setFinestSpacing(openLevel(image, 0).spacing);
    return d;
  }

  std::optional<SlabSeries> openSlabs(const fs::path& path,
                                      const ReadOptions& options) const override {
    const std::vector<Image> images = imagesOf(path);
    const std::size_t index = chooseSeries(path, options, namesOf(images));
    const Image& image = images[index];
    // Level 0 unless one is asked for (checked by chooseLevel): slabs need not fit in memory.
    const std::size_t levelIndex =
        options.level ? chooseLevel(path, options, std::vector<std::size_t>(image.levels.size()))
                      : 0;
    Level level = openLevel(image, levelIndex);
    SlabSeries series;
    series.shape = {zarr::voxelTypeFor(level.array.element()), level.extent, level.spacing,
                    level.unit, level.channels};
    series.frames = level.frames;
    series.channels = channelsOf(image, level.channels);
    series.source = path.string();
    series.reader = std::string(name());
    series.slabs = std::make_shared<ZarrSlabs>(std::move(level), options.threads);
    return series;
  }

  std::shared_ptr<const BrickSource> openBricks(const fs::path& path,
                                                const ReadOptions& options) const override {
    const std::vector<Image> images = imagesOf(path);
    const std::size_t index = chooseSeries(path, options, namesOf(images));
    const Image& image = images[index];
    std::vector<Level> levels;
    for (std::size_t l = 0; l < image.levels.size(); ++l) {
      levels.push_back(openLevel(image, l));
      const Level& level = levels.back();
      if (level.channels != levels[0].channels || level.frames != levels[0].frames ||
          level.array.element() != levels[0].array.element())
        throw Error(ErrorCode::Inconsistent, level.array.folder(),
                    "level " + std::to_string(l) +
                        " differs from level 0 in channels, time points or data type");
    }
    return std::make_shared<ZarrBricks>(std::move(levels), path.string());
  }

 private:
  static void finish(Dataset& d, const std::vector<Image>& images, std::size_t index) {
    if (images.size() > 1 || !images[index].name.empty())
      d.setSeries(images[index].name);
  }
};

}  // namespace

std::unique_ptr<Reader> makeZarrReader() {
  return std::make_unique<ZarrReader>();
}

}  // namespace fluxel

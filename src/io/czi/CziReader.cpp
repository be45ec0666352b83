// Zeiss CZI reader (ZISRAW files written by ZEN, libCZI and pylibCZIrw).
//
// Layout: a file is a chain of segments, each a 32-byte header (a 16-byte id such as
// "ZISRAWFILE", the int64 allocated and used sizes of the data that follows) and its data.
// - ZISRAWFILE at offset 0: major/minor version, two GUIDs, the file part, and the offsets of
//   the subblock directory, the metadata and the attachment directory.
// - ZISRAWDIRECTORY: an int32 entry count, 124 reserved bytes, then one DirectoryEntryDV per
//   subblock: schema "DV", int32 pixel type, int64 file position, int32 file part, int32
//   compression, byte pyramid type, 5 spare bytes, int32 dimension count and as many
//   20-byte dimension entries (4-character id, int32 start, int32 size, float start
//   coordinate, int32 stored size).
// - ZISRAWSUBBLOCK: int32 metadata size, int32 attachment size, int64 data size, a copy of
//   the directory entry, padding to 256 bytes (or further, for entries of many dimensions),
//   then the subblock's XML metadata, its pixels and its attachment.
// - ZISRAWMETADATA: int32 XML size, int32 attachment size, 248 reserved bytes, the XML.
//
// What is read:
// - Scenes (dimension S) are the series, named by Metadata/Information/Image/Dimensions/S/
//   Scenes/Scene Name ("TR1", "P1") or else "Scene N" (N from 1); a file without S is one
//   series without a name.
// - Mosaic tiles (dimension M) are placed by their X/Y start into one plane per scene, the
//   bounding box of the scene's tiles. Where tiles overlap, the tile of the higher M index
//   wins (tiles are drawn in M order, then in directory order), as ZEN shows them by default.
//   Parts of the box no tile covers are 0.
// - Z, C and T: their ranges over the whole file give the planes, channels and time points
//   of every scene. A (t, c, z) plane of a scene that no subblock holds stays 0 and a note
//   counts such planes. Any other dimension with more than one value (phases H, views V,
//   illuminations I, rotations R…) is read at its first value only, with a note; B (the old
//   block index) is ignored.
// - Pixel types: Gray8 (UInt8), Gray16 (UInt16), Gray32Float (Float32); the colour types
//   Bgr24, Bgr48 and Bgr96Float are read as three channels in the order R, G, B (the stored
//   order is B, G, R). Other pixel types (Bgra32, Gray32, Gray64, the complex ones) and
//   subblocks of different types in one scene are refused (Unsupported).
// - Compression: 0 (none), 5 Zstd0 (one zstd frame), 6 Zstd1 (a header of its own length in
//   its first byte, then chunks: chunk type 1 carries a byte whose bit 0 says the 16-bit
//   samples were split into all low bytes, then all high bytes; then the zstd frame), 4
//   JPEG-XR (jxrlib). JPEG, LZW and camera-specific compressions are refused, naming the
//   subblock.
// - Pyramid subblocks (pyramid type other than 0, or a stored size smaller than the size)
//   are skipped: only full resolution is read, one level.
// - Spacing: Metadata/Scaling/Items/Distance Id="X|Y|Z" Value, in metres, converted to µm.
//   A file without scaling (Values 0 or missing) keeps spacing 1 and no unit, with a note;
//   a missing Z distance takes the X one.
// - Channels: Metadata/Information/Image/Dimensions/Channels/Channel Name and Color
//   (#AARRGGBB), falling back to Metadata/DisplaySetting/Channels/Channel; the display
//   setting's Low/High (fractions of the pixel type's full range) give the display range.
// - Subblocks in another file of a multi-file CZI (file part other than 0) are refused.
// Every block is read through BinaryFile: a segment past the end of the file is
// Error(Truncated), a segment whose id is not the one expected Error(Corrupt), sizes that
// disagree with the directory Error(Inconsistent).

#include "io/Readers.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

#include <pugixml.hpp>

#include "core/Error.h"
#include "io/BinaryFile.h"
#include "io/Codecs.h"
#include "io/MemoryBudget.h"
#include "io/czi/JxrDecode.h"

namespace fluxel {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t kSegmentHeader = 32;
constexpr std::uint64_t kMaxEntries = 10'000'000;

enum PixelType : std::int32_t {
  Gray8 = 0,
  Gray16 = 1,
  Gray32Float = 2,
  Bgr24 = 3,
  Bgr48 = 4,
  Bgr96Float = 8,
  Bgra32 = 9,
  Gray64ComplexFloat = 10,
  Bgr192ComplexFloat = 11,
  Gray32 = 12,
  Gray64 = 13,
};

enum Compression : std::int32_t {
  Uncompressed = 0,
  Jpg = 1,
  Lzw = 2,
  JpgXr = 4,
  Zstd0 = 5,
  Zstd1 = 6,
};

std::string pixelTypeName(std::int32_t type) {
  switch (type) {
    case Gray8:
      return "Gray8";
    case Gray16:
      return "Gray16";
    case Gray32Float:
      return "Gray32Float";
    case Bgr24:
      return "Bgr24";
    case Bgr48:
      return "Bgr48";
    case Bgr96Float:
      return "Bgr96Float";
    case Bgra32:
      return "Bgra32";
    case Gray64ComplexFloat:
      return "Gray64ComplexFloat";
    case Bgr192ComplexFloat:
      return "Bgr192ComplexFloat";
    case Gray32:
      return "Gray32";
    case Gray64:
      return "Gray64";
    default:
      return "pixel type " + std::to_string(type);
  }
}

// The voxel type and the samples per pixel of the pixel types read; nullopt for the others.
struct PixelFormat {
  VoxelType type;
  std::size_t samples;  // 1, or 3 for B G R
  std::size_t bytesPerSample() const { return bytesPerVoxel(type); }
  std::size_t bytesPerPixel() const { return samples * bytesPerSample(); }
};

std::optional<PixelFormat> pixelFormat(std::int32_t type) {
  switch (type) {
    case Gray8:
      return PixelFormat{VoxelType::UInt8, 1};
    case Gray16:
      return PixelFormat{VoxelType::UInt16, 1};
    case Gray32Float:
      return PixelFormat{VoxelType::Float32, 1};
    case Bgr24:
      return PixelFormat{VoxelType::UInt8, 3};
    case Bgr48:
      return PixelFormat{VoxelType::UInt16, 3};
    case Bgr96Float:
      return PixelFormat{VoxelType::Float32, 3};
    default:
      return std::nullopt;
  }
}

std::string compressionName(std::int32_t compression) {
  switch (compression) {
    case Uncompressed:
      return "uncompressed";
    case Jpg:
      return "JPEG";
    case Lzw:
      return "LZW";
    case JpgXr:
      return "JPEG-XR";
    case Zstd0:
      return "Zstd0";
    case Zstd1:
      return "Zstd1";
    default:
      return "compression " + std::to_string(compression);
  }
}

// One subblock as the directory lists it.
struct Entry {
  std::size_t index = 0;  // in the directory
  std::int32_t pixelType = 0;
  std::uint64_t position = 0;
  std::int32_t filePart = 0;
  std::int32_t compression = 0;
  std::uint8_t pyramid = 0;
  std::int64_t x = 0, y = 0;           // start
  std::int64_t width = 0, height = 0;  // size
  std::int64_t storedWidth = 0, storedHeight = 0;
  std::int64_t z = 0, c = 0, t = 0, s = 0, m = 0;
  bool hasS = false;
  std::vector<std::pair<std::string, std::int64_t>> others;  // further dimensions' starts

  bool fullResolution() const {
    return pyramid == 0 && storedWidth == width && storedHeight == height;
  }
  std::string describe() const {
    return "subblock " + std::to_string(index) + " at offset " + std::to_string(position);
  }
};

struct Range {
  std::int64_t first = 0, last = -1;
  std::size_t count() const {
    return last < first ? 0 : static_cast<std::size_t>(last - first + 1);
  }
  void add(std::int64_t v) {
    if (last < first) {
      first = last = v;
    } else {
      first = std::min(first, v);
      last = std::max(last, v);
    }
  }
};

struct Scene {
  std::int64_t index = 0;  // S
  std::string name;
  std::int64_t x0 = 0, y0 = 0;
  std::size_t width = 0, height = 0;
  std::size_t tiles = 0;              // distinct M indices
  std::vector<const Entry*> entries;  // full resolution, in drawing order
  std::size_t missingPlanes = 0;
  std::size_t skippedPyramid = 0;
};

// What a CZI holds, from its header, directory and metadata.
struct Layout {
  std::vector<Entry> entries;
  std::vector<Scene> scenes;
  Range z, c, t;
  PixelFormat format{VoxelType::UInt16, 1};
  std::string pixelTypeLabel;
  glm::dvec3 spacing{1.0};
  std::string unit;
  std::vector<ChannelInfo> channels;  // one per read channel (three per C for colour types)
  std::vector<std::string> notes;     // for every scene
};

std::string segmentId(std::span<const std::byte> header) {
  std::string id(reinterpret_cast<const char*>(header.data()), 16);
  id.resize(std::strlen(id.c_str()));
  return id;
}

// Readable form of a damaged id for messages: printable ASCII kept, the rest as '?'.
std::string printable(const std::string& text) {
  std::string out;
  for (unsigned char ch : text)
    out += (ch >= 0x20 && ch < 0x7f) ? static_cast<char>(ch) : '?';
  return out;
}

// Reads the segment header at `offset`, checks its id, and returns the data's used size.
std::uint64_t segmentAt(const BinaryFile& file, std::uint64_t offset, std::string_view id,
                        std::string_view what) {
  std::array<std::byte, kSegmentHeader> header;
  file.read(offset, header, std::string(what) + " segment header");
  const std::string found = segmentId(header);
  if (found != id) {
    throw Error(ErrorCode::Corrupt, file.path(),
                std::string(what) + " at offset " + std::to_string(offset) + " should be a " +
                    std::string(id) + " segment, but its id reads \"" + printable(found) + "\"");
  }
  ByteReader r(header, file.path(), what);
  r.skip(16);
  const std::int64_t allocated = r.i64();
  const std::int64_t used = r.i64();
  const std::int64_t size = used > 0 ? used : allocated;
  if (size < 0 || used > allocated) {
    throw Error(ErrorCode::Corrupt, file.path(),
                std::string(what) + " at offset " + std::to_string(offset) +
                    " has impossible sizes (allocated " + std::to_string(allocated) + ", used " +
                    std::to_string(used) + " bytes)");
  }
  return static_cast<std::uint64_t>(size);
}

std::uint64_t checkedOffset(const BinaryFile& file, std::int64_t offset, std::string_view what) {
  if (offset <= 0 || static_cast<std::uint64_t>(offset) + kSegmentHeader > file.size()) {
    throw Error(offset <= 0 ? ErrorCode::Corrupt : ErrorCode::Truncated, file.path(),
                "the file header places the " + std::string(what) + " at offset " +
                    std::to_string(offset) + ", outside the file (" + std::to_string(file.size()) +
                    " bytes)");
  }
  return static_cast<std::uint64_t>(offset);
}

std::vector<Entry> readDirectory(const BinaryFile& file, std::uint64_t offset) {
  const std::uint64_t size = segmentAt(file, offset, "ZISRAWDIRECTORY", "the subblock directory");
  const std::vector<std::byte> data =
      file.bytes(offset + kSegmentHeader, size, "the subblock directory");
  ByteReader r(data, file.path(), "the subblock directory");
  const std::int32_t count = r.i32();
  r.skip(124);
  if (count < 0 || static_cast<std::uint64_t>(count) > kMaxEntries ||
      static_cast<std::uint64_t>(count) * 32 > r.remaining()) {
    throw Error(ErrorCode::Corrupt, file.path(),
                "the subblock directory at offset " + std::to_string(offset) + " lists " +
                    std::to_string(count) + " subblocks, more than its " + std::to_string(size) +
                    " bytes hold");
  }
  std::vector<Entry> entries(static_cast<std::size_t>(count));
  for (std::size_t i = 0; i < entries.size(); ++i) {
    Entry& e = entries[i];
    e.index = i;
    const std::string schema = r.text(2);
    if (schema != "DV") {
      throw Error(ErrorCode::Corrupt, file.path(),
                  "directory entry " + std::to_string(i) + " has schema \"" + printable(schema) +
                      "\" where \"DV\" was expected");
    }
    e.pixelType = r.i32();
    const std::int64_t position = r.i64();
    e.filePart = r.i32();
    e.compression = r.i32();
    e.pyramid = r.u8();
    r.skip(5);
    const std::int32_t dims = r.i32();
    if (dims < 0 || static_cast<std::uint64_t>(dims) * 20 > r.remaining()) {
      throw Error(ErrorCode::Corrupt, file.path(),
                  "directory entry " + std::to_string(i) + " claims " + std::to_string(dims) +
                      " dimensions, more than the directory holds");
    }
    if (position < 0) {
      throw Error(ErrorCode::Corrupt, file.path(),
                  "directory entry " + std::to_string(i) + " places its subblock at offset " +
                      std::to_string(position));
    }
    e.position = static_cast<std::uint64_t>(position);
    bool hasX = false, hasY = false;
    for (std::int32_t d = 0; d < dims; ++d) {
      const std::string id = r.text(4);
      const std::int32_t start = r.i32();
      const std::int32_t extent = r.i32();
      r.f32();  // start coordinate: not needed
      const std::int32_t stored = r.i32();
      if (id == "X") {
        e.x = start, e.width = extent, e.storedWidth = stored, hasX = true;
      } else if (id == "Y") {
        e.y = start, e.height = extent, e.storedHeight = stored, hasY = true;
      } else if (id == "Z" || id == "C" || id == "T") {
        if (extent != 1) {
          throw Error(ErrorCode::Unsupported, file.path(),
                      "subblock " + std::to_string(i) + " spans " + std::to_string(extent) + " " +
                          id + " positions in one block, which is not read");
        }
        (id == "Z" ? e.z : id == "C" ? e.c : e.t) = start;
      } else if (id == "S") {
        e.s = start, e.hasS = true;
      } else if (id == "M") {
        e.m = start;
      } else if (id != "B") {
        e.others.emplace_back(id, start);
      }
    }
    if (!hasX || !hasY || e.width <= 0 || e.height <= 0 || e.storedWidth <= 0 ||
        e.storedHeight <= 0) {
      throw Error(ErrorCode::Corrupt, file.path(),
                  "directory entry " + std::to_string(i) + " gives no valid X and Y size");
    }
  }
  return entries;
}

std::string readMetadataXml(const BinaryFile& file, std::uint64_t offset) {
  const std::uint64_t size = segmentAt(file, offset, "ZISRAWMETADATA", "the metadata");
  std::array<std::byte, 8> head;
  file.read(offset + kSegmentHeader, head, "the metadata header");
  ByteReader r(head, file.path(), "the metadata header");
  const std::int32_t xmlSize = r.i32();
  if (xmlSize < 0 || static_cast<std::uint64_t>(xmlSize) + 256 > size) {
    throw Error(ErrorCode::Corrupt, file.path(),
                "the metadata at offset " + std::to_string(offset) + " claims " +
                    std::to_string(xmlSize) + " bytes of XML, more than its segment holds");
  }
  const std::vector<std::byte> xml = file.bytes(
      offset + kSegmentHeader + 256, static_cast<std::uint64_t>(xmlSize), "the metadata XML");
  return std::string(reinterpret_cast<const char*>(xml.data()), xml.size());
}

// "#FFFF7E00" (ARGB) or "#FF7E00" as an RGB colour in [0, 1].
std::optional<glm::vec3> parseColor(std::string_view text) {
  if (text.starts_with("#"))
    text.remove_prefix(1);
  if (text.size() != 8 && text.size() != 6)
    return std::nullopt;
  std::uint32_t value = 0;
  for (char ch : text) {
    int digit = -1;
    if (ch >= '0' && ch <= '9')
      digit = ch - '0';
    else if (ch >= 'a' && ch <= 'f')
      digit = ch - 'a' + 10;
    else if (ch >= 'A' && ch <= 'F')
      digit = ch - 'A' + 10;
    if (digit < 0)
      return std::nullopt;
    value = value * 16 + static_cast<std::uint32_t>(digit);
  }
  return glm::vec3(static_cast<float>((value >> 16) & 0xff) / 255.0f,
                   static_cast<float>((value >> 8) & 0xff) / 255.0f,
                   static_cast<float>(value & 0xff) / 255.0f);
}

std::optional<double> parseNumber(const char* text) {
  if (!text || !*text)
    return std::nullopt;
  char* end = nullptr;
  const double value = std::strtod(text, &end);
  if (end == text || !std::isfinite(value))
    return std::nullopt;
  return value;
}

struct Metadata {
  std::optional<glm::dvec3> spacing;  // µm
  bool missingZ = false;
  struct Channel {
    std::string name;
    std::optional<glm::vec3> color;
    std::optional<double> low, high;  // fractions of the type's range
  };
  std::vector<Channel> channels;
  std::map<std::int64_t, std::string> sceneNames;
  std::optional<int> bits;
};

Metadata parseMetadata(const fs::path& path, const std::string& xml) {
  Metadata meta;
  if (xml.empty())
    return meta;
  pugi::xml_document doc;
  const pugi::xml_parse_result parsed = doc.load_buffer(xml.data(), xml.size());
  if (!parsed) {
    throw Error(ErrorCode::Corrupt, path,
                std::string("the metadata XML is damaged: ") + parsed.description() +
                    " at character " + std::to_string(parsed.offset));
  }
  const pugi::xml_node root = doc.child("ImageDocument").child("Metadata");
  double distance[3] = {0, 0, 0};
  for (pugi::xml_node d : root.child("Scaling").child("Items").children("Distance")) {
    const std::string id = d.attribute("Id").as_string();
    const std::optional<double> value = parseNumber(d.child_value("Value"));
    const int axis = id == "X" ? 0 : id == "Y" ? 1 : id == "Z" ? 2 : -1;
    if (axis >= 0 && value && *value > 0)
      distance[axis] = *value * 1e6;  // metres to µm
  }
  if (distance[0] > 0) {
    const double y = distance[1] > 0 ? distance[1] : distance[0];
    meta.missingZ = !(distance[2] > 0);
    meta.spacing = glm::dvec3(distance[0], y, meta.missingZ ? distance[0] : distance[2]);
  }
  const pugi::xml_node image = root.child("Information").child("Image");
  // A bit count outside 1..64 is no bit count (and converting one past int's range would be
  // undefined): it is left out.
  if (const std::optional<double> bits = parseNumber(image.child_value("ComponentBitCount"));
      bits && *bits >= 1 && *bits <= 64)
    meta.bits = static_cast<int>(*bits);
  const pugi::xml_node dims = image.child("Dimensions");
  for (pugi::xml_node ch : dims.child("Channels").children("Channel")) {
    Metadata::Channel c;
    c.name = ch.attribute("Name").as_string();
    c.color = parseColor(ch.child_value("Color"));
    meta.channels.push_back(std::move(c));
  }
  std::size_t i = 0;
  for (pugi::xml_node ch : root.child("DisplaySetting").child("Channels").children("Channel")) {
    if (i >= meta.channels.size())
      meta.channels.emplace_back();
    Metadata::Channel& c = meta.channels[i++];
    if (c.name.empty())
      c.name = ch.attribute("Name").as_string();
    if (!c.color)
      c.color = parseColor(ch.child_value("Color"));
    c.low = parseNumber(ch.child_value("Low"));
    c.high = parseNumber(ch.child_value("High"));
  }
  std::int64_t position = 0;
  for (pugi::xml_node scene : dims.child("S").child("Scenes").children("Scene")) {
    const std::int64_t index = scene.attribute("Index").as_llong(position);
    const std::string name = scene.attribute("Name").as_string();
    if (!name.empty())
      meta.sceneNames[index] = name;
    ++position;
  }
  return meta;
}

std::string plural(std::size_t n, const std::string& word) {
  return std::to_string(n) + " " + word + (n == 1 ? "" : "s");
}

Layout readLayout(const BinaryFile& file) {
  const fs::path& path = file.path();
  segmentAt(file, 0, "ZISRAWFILE", "the file header");
  std::array<std::byte, 80> headerData;
  file.read(kSegmentHeader, headerData, "the file header");
  ByteReader h(headerData, path, "the file header");
  const std::int32_t major = h.i32();
  h.i32();     // minor
  h.skip(8);   // reserved
  h.skip(32);  // primary file GUID, file GUID
  h.i32();     // file part
  const std::int64_t directoryAt = h.i64();
  const std::int64_t metadataAt = h.i64();
  if (major != 1) {
    throw Error(ErrorCode::Unsupported, path,
                "is a CZI of format version " + std::to_string(major) + "; version 1 is read");
  }

  Layout layout;
  layout.entries = readDirectory(file, checkedOffset(file, directoryAt, "subblock directory"));
  if (layout.entries.empty())
    throw Error(ErrorCode::Inconsistent, path, "the subblock directory lists no subblocks");
  for (const Entry& e : layout.entries) {
    if (e.position + kSegmentHeader > file.size()) {
      throw Error(ErrorCode::Truncated, path,
                  e.describe() + " lies past the end of the file (" + std::to_string(file.size()) +
                      " bytes)");
    }
  }
  const Metadata meta = parseMetadata(
      path, metadataAt > 0 ? readMetadataXml(file, checkedOffset(file, metadataAt, "metadata"))
                           : std::string());

  // Which subblocks are read, their pixel type, and the ranges of Z, C, T.
  std::map<std::int64_t, Scene> scenes;
  std::map<std::string, std::set<std::int64_t>> otherValues;
  bool anyS = false;
  std::optional<std::int32_t> pixelType;
  for (const Entry& e : layout.entries) {
    anyS = anyS || e.hasS;
    Scene& scene = scenes[e.s];
    scene.index = e.s;
    if (!e.fullResolution()) {
      ++scene.skippedPyramid;
      continue;
    }
    for (const auto& [id, start] : e.others)
      otherValues[id].insert(start);
  }
  // Other dimensions: only their first value is read.
  std::map<std::string, std::int64_t> firstOther;
  for (const auto& [id, values] : otherValues) {
    firstOther[id] = *values.begin();
    if (values.size() > 1) {
      layout.notes.push_back("the " + id + " axis (" + std::to_string(values.size()) +
                             " values) is not read: only its first value, " +
                             std::to_string(*values.begin()) + ", is shown");
    }
  }
  for (const Entry& e : layout.entries) {
    if (!e.fullResolution())
      continue;
    bool first = true;
    for (const auto& [id, start] : e.others)
      first = first && start == firstOther[id];
    if (!first)
      continue;
    if (e.filePart != 0) {
      throw Error(ErrorCode::Unsupported, path,
                  e.describe() + " lies in part " + std::to_string(e.filePart) +
                      " of a CZI split into several files, which is not read");
    }
    const std::optional<PixelFormat> format = pixelFormat(e.pixelType);
    if (!format) {
      throw Error(ErrorCode::Unsupported, path,
                  e.describe() + " has pixel type " + pixelTypeName(e.pixelType) +
                      ", which is not read (Gray8, Gray16, Gray32Float, Bgr24, Bgr48 and "
                      "Bgr96Float are)");
    }
    if (pixelType && *pixelType != e.pixelType) {
      throw Error(ErrorCode::Unsupported, path,
                  "holds subblocks of different pixel types (" + pixelTypeName(*pixelType) +
                      " and " + pixelTypeName(e.pixelType) + " in " + e.describe() +
                      "), which are not read together");
    }
    pixelType = e.pixelType;
    layout.format = *format;
    layout.z.add(e.z);
    layout.c.add(e.c);
    layout.t.add(e.t);
    scenes[e.s].entries.push_back(&e);
  }
  if (!pixelType)
    throw Error(ErrorCode::Inconsistent, path, "holds no subblock of full resolution");
  layout.pixelTypeLabel = pixelTypeName(*pixelType);
  constexpr std::int64_t kMaxSide = std::int64_t(1) << 31;
  if (layout.z.count() > 1'000'000 || layout.c.count() > 100'000 || layout.t.count() > 10'000'000) {
    throw Error(ErrorCode::Corrupt, path,
                "the subblocks span " + std::to_string(layout.z.count()) + " z planes, " +
                    std::to_string(layout.c.count()) + " channels and " +
                    std::to_string(layout.t.count()) + " time points, more than a file holds");
  }

  for (auto& [index, scene] : scenes) {
    if (scene.entries.empty())
      continue;
    std::int64_t x0 = std::numeric_limits<std::int64_t>::max(), y0 = x0;
    std::int64_t x1 = std::numeric_limits<std::int64_t>::min(), y1 = x1;
    std::set<std::int64_t> tiles;
    std::set<std::tuple<std::int64_t, std::int64_t, std::int64_t>> planes;
    for (const Entry* e : scene.entries) {
      x0 = std::min(x0, e->x), y0 = std::min(y0, e->y);
      x1 = std::max(x1, e->x + e->width), y1 = std::max(y1, e->y + e->height);
      tiles.insert(e->m);
      planes.insert({e->t, e->c, e->z});
    }
    if (x1 - x0 > kMaxSide || y1 - y0 > kMaxSide) {
      throw Error(ErrorCode::Corrupt, path,
                  "the tiles of scene " + std::to_string(index) + " span " +
                      std::to_string(x1 - x0) + "×" + std::to_string(y1 - y0) +
                      " pixels, more than a plane holds");
    }
    scene.x0 = x0, scene.y0 = y0;
    scene.width = static_cast<std::size_t>(x1 - x0);
    scene.height = static_cast<std::size_t>(y1 - y0);
    scene.tiles = tiles.size();
    scene.missingPlanes = layout.z.count() * layout.c.count() * layout.t.count() - planes.size();
    std::stable_sort(scene.entries.begin(), scene.entries.end(),
                     [](const Entry* a, const Entry* b) {
                       return std::tie(a->t, a->c, a->z, a->m) < std::tie(b->t, b->c, b->z, b->m);
                     });
    if (const auto named = meta.sceneNames.find(index); named != meta.sceneNames.end())
      scene.name = named->second;
    else if (anyS)
      scene.name = "Scene " + std::to_string(index + 1);
    layout.scenes.push_back(std::move(scene));
  }

  // Spacing, channels.
  if (meta.spacing) {
    layout.spacing = *meta.spacing;
    layout.unit = "µm";
    if (meta.missingZ && layout.z.count() > 1)
      layout.notes.push_back(
          "the file stores no z step: the z spacing is taken to be the x spacing");
  } else {
    layout.notes.push_back("the file stores no voxel size: spacing 1 without a unit");
  }
  const bool colour = layout.format.samples == 3;
  const double full = layout.format.type == VoxelType::UInt8    ? 255.0
                      : layout.format.type == VoxelType::UInt16 ? 65535.0
                                                                : 0.0;
  for (std::size_t c = 0; c < layout.c.count(); ++c) {
    const std::size_t metaIndex = static_cast<std::size_t>(layout.c.first) + c;
    const Metadata::Channel* m =
        metaIndex < meta.channels.size() ? &meta.channels[metaIndex] : nullptr;
    std::string name = m && !m->name.empty() ? m->name : "Channel " + std::to_string(c + 1);
    if (colour) {
      static const char* const rgb[] = {"R", "G", "B"};
      for (int k = 0; k < 3; ++k) {
        glm::vec3 color(0.0f);
        color[k] = 1.0f;
        layout.channels.emplace_back(
            layout.c.count() == 1 ? std::string(rgb[k]) : name + " " + rgb[k], color);
      }
      continue;
    }
    ChannelInfo info(name, m ? m->color : std::nullopt);
    if (m && m->high && full > 0 && *m->high > m->low.value_or(0.0))
      info.displayRange = glm::dvec2(m->low.value_or(0.0) * full, *m->high * full);
    layout.channels.push_back(std::move(info));
  }
  if (colour)
    layout.notes.push_back("colour pixels (" + layout.pixelTypeLabel +
                           ") are read as channels R, G, B");
  if (meta.bits && layout.format.type == VoxelType::UInt16 && *meta.bits > 8 && *meta.bits < 16)
    layout.notes.push_back(std::to_string(*meta.bits) + "-bit data in 16-bit voxels");
  return layout;
}

std::vector<std::string> sceneNotes(const Layout& layout, const Scene& scene) {
  std::vector<std::string> notes = layout.notes;
  if (scene.tiles > 1) {
    notes.push_back(plural(scene.tiles, "mosaic tile") + " placed by their stored positions into " +
                    std::to_string(scene.width) + "×" + std::to_string(scene.height) +
                    " pixels; where tiles overlap, the higher M index is shown");
  }
  if (scene.missingPlanes > 0) {
    notes.push_back(plural(scene.missingPlanes, "plane") + " of " +
                    std::to_string(layout.z.count() * layout.c.count() * layout.t.count()) +
                    " (t, c, z) " + (scene.missingPlanes == 1 ? "is" : "are") +
                    " missing from the file and read as zeros");
  }
  if (scene.skippedPyramid > 0) {
    notes.push_back("the file holds a pyramid (" + plural(scene.skippedPyramid, "subblock") +
                    " of lower resolution); only the full resolution is read");
  }
  return notes;
}

// Zstd1: a header whose first byte is its own length, then chunks (type 1: one byte whose bit
// 0 says the 16-bit samples are stored as all low bytes, then all high bytes), then the frame.
std::span<const std::byte> zstd1Payload(const fs::path& path, const Entry& e,
                                        std::span<const std::byte> data, bool& hiLo) {
  hiLo = false;
  if (data.empty())
    throw Error(ErrorCode::Corrupt, path, e.describe() + " holds no Zstd1 header");
  const std::size_t headerSize = std::to_integer<std::size_t>(data[0]);
  if (headerSize < 1 || headerSize > data.size()) {
    throw Error(ErrorCode::Corrupt, path,
                e.describe() + " has a Zstd1 header of " + std::to_string(headerSize) +
                    " bytes, which does not fit its data");
  }
  std::size_t at = 1;
  while (at < headerSize) {
    const std::uint8_t type = std::to_integer<std::uint8_t>(data[at]);
    if (type == 1 && at + 1 < headerSize) {
      hiLo = (std::to_integer<std::uint8_t>(data[at + 1]) & 1) != 0;
      at += 2;
    } else {
      throw Error(ErrorCode::Unsupported, path,
                  e.describe() + " has a Zstd1 header chunk of type " + std::to_string(type) +
                      ", which is not read");
    }
  }
  return data.subspan(headerSize);
}

// The pixels of one subblock, `width` × `height` × bytes per pixel, stored order.
std::vector<std::byte> decodeSubblock(const BinaryFile& file, const Entry& e,
                                      const PixelFormat& format, const ReadOptions& options) {
  const fs::path& path = file.path();
  const std::uint64_t used = segmentAt(file, e.position, "ZISRAWSUBBLOCK", e.describe());
  std::array<std::byte, 48> head;
  file.read(e.position + kSegmentHeader, head, e.describe() + " header");
  ByteReader r(head, path, e.describe() + " header");
  const std::int32_t metadataSize = r.i32();
  r.i32();  // attachment size
  const std::int64_t dataSize = r.i64();
  r.skip(28);  // the entry's copy up to its dimension count
  const std::int32_t dims = r.i32();
  if (metadataSize < 0 || dataSize < 0 || dims < 0 || dims > 1000) {
    throw Error(ErrorCode::Corrupt, path, e.describe() + " has a damaged header");
  }
  const std::uint64_t headerSize = std::max<std::uint64_t>(256, 16 + 32 + 20 * std::uint64_t(dims));
  const std::uint64_t dataAt =
      e.position + kSegmentHeader + headerSize + std::uint64_t(metadataSize);
  if (headerSize + std::uint64_t(metadataSize) + std::uint64_t(dataSize) > used) {
    throw Error(ErrorCode::Corrupt, path,
                e.describe() + " says it holds " + std::to_string(dataSize) +
                    " bytes of pixels, more than its segment of " + std::to_string(used) +
                    " bytes");
  }
  const std::size_t bytes =
      checkedByteCount(path,
                       {static_cast<std::size_t>(e.width), static_cast<std::size_t>(e.height),
                        format.bytesPerPixel()},
                       options);
  const std::vector<std::byte> data =
      file.bytes(dataAt, static_cast<std::uint64_t>(dataSize), e.describe());
  std::vector<std::byte> pixels;
  const std::string what = e.describe();
  switch (e.compression) {
    case Uncompressed:
      if (data.size() < bytes) {
        throw Error(ErrorCode::Inconsistent, path,
                    what + " holds " + std::to_string(data.size()) + " bytes, but " +
                        std::to_string(e.width) + "×" + std::to_string(e.height) + " pixels of " +
                        pixelTypeName(e.pixelType) + " take " + std::to_string(bytes));
      }
      pixels.assign(data.begin(), data.begin() + static_cast<std::ptrdiff_t>(bytes));
      break;
    case Zstd0:
      pixels.resize(bytes);
      decompress(Codec::Zstd, data, pixels, path, what);
      break;
    case Zstd1: {
      bool hiLo = false;
      const std::span<const std::byte> frame = zstd1Payload(path, e, data, hiLo);
      pixels.resize(bytes);
      decompress(Codec::Zstd, frame, pixels, path, what);
      if (hiLo) {
        if (format.bytesPerSample() != 2) {
          throw Error(ErrorCode::Unsupported, path,
                      what + " packs bytes in halves (Zstd1 hi/lo), which only 16-bit pixels may");
        }
        std::vector<std::byte> unpacked(bytes);
        const std::size_t half = bytes / 2;
        for (std::size_t i = 0; i < half; ++i) {
          unpacked[2 * i] = pixels[i];
          unpacked[2 * i + 1] = pixels[half + i];
        }
        pixels.swap(unpacked);
      }
      break;
    }
    case JpgXr:
      pixels.resize(bytes);
      decodeJpegXr(data, static_cast<std::size_t>(e.width), static_cast<std::size_t>(e.height),
                   format.type, format.samples, pixels, path, what);
      break;
    default:
      throw Error(ErrorCode::Unsupported, path,
                  what + " is compressed as " + compressionName(e.compression) +
                      ", which is not read (uncompressed, Zstd0, Zstd1 and JPEG-XR are)");
  }
  return pixels;
}

// Copies a tile's pixels into the channel volumes of one time point at plane `z`.
void placeTile(const Layout& layout, const Scene& scene, const Entry& e,
               std::span<const std::byte> pixels, std::vector<Volume*>& volumes, std::size_t z) {
  const PixelFormat& f = layout.format;
  const std::size_t bps = f.bytesPerSample();
  const std::size_t width = static_cast<std::size_t>(e.width);
  const std::size_t ox = static_cast<std::size_t>(e.x - scene.x0);
  const std::size_t oy = static_cast<std::size_t>(e.y - scene.y0);
  for (std::size_t k = 0; k < volumes.size(); ++k) {
    std::byte* base = volumes[k]->bytes().data();
    // Stored sample order is B, G, R: channel k (R, G, B) is sample 2 - k.
    const std::size_t sample = f.samples == 3 ? 2 - k : 0;
    for (std::size_t y = 0; y < static_cast<std::size_t>(e.height); ++y) {
      std::byte* out = base + volumes[k]->index(ox, oy + y, z) * bps;
      const std::byte* in = pixels.data() + (y * width * f.samples + sample) * bps;
      if (f.samples == 1) {
        std::memcpy(out, in, width * bps);
      } else {
        for (std::size_t x = 0; x < width; ++x)
          std::memcpy(out + x * bps, in + x * f.samples * bps, bps);
      }
    }
  }
}

SeriesInfo describe(const Layout& layout, const Scene& scene) {
  SeriesInfo info;
  info.name = scene.name;
  info.extent = Extent{scene.width, scene.height, layout.z.count()};
  info.frames = layout.t.count();
  info.type = layout.format.type;
  info.spacing = layout.spacing;
  info.unit = layout.unit;
  info.channels = layout.channels;
  info.tiles = scene.tiles;
  info.levels = {info.extent};
  info.notes = sceneNotes(layout, scene);
  return info;
}

std::vector<std::string> sceneNames(const Layout& layout) {
  std::vector<std::string> names;
  for (const Scene& s : layout.scenes)
    names.push_back(s.name);
  return names;
}

class CziReader final : public Reader {
 public:
  std::string_view name() const override { return "czi"; }

  bool probe(const ProbeInput& input) const override {
    constexpr std::string_view magic("ZISRAWFILE\0\0\0\0\0\0", 16);
    return input.head.size() >= magic.size() &&
           std::memcmp(input.head.data(), magic.data(), magic.size()) == 0;
  }

  std::vector<SeriesInfo> listSeries(const fs::path& path, const ReadOptions&) const override {
    const BinaryFile file(path);
    const Layout layout = readLayout(file);
    std::vector<SeriesInfo> series;
    for (const Scene& scene : layout.scenes)
      series.push_back(describe(layout, scene));
    return series;
  }

  Dataset read(const fs::path& path, const ReadOptions& options) const override {
    const BinaryFile file(path);
    const Layout layout = readLayout(file);
    const Scene& scene = layout.scenes[chooseSeries(path, options, sceneNames(layout))];
    const std::size_t channels = layout.channels.size();
    const std::size_t frames = layout.t.count();
    const Extent extent{scene.width, scene.height, layout.z.count()};
    checkedByteCount(
        path, {extent.x, extent.y, extent.z, channels, frames, bytesPerVoxel(layout.format.type)},
        options);
    Dataset dataset(layout.channels, frames);
    std::vector<std::vector<Volume>> volumes(frames);
    for (auto& frame : volumes) {
      for (std::size_t c = 0; c < channels; ++c) {
        frame.push_back(Volume::zeros(layout.format.type, extent));
        frame.back().setSpacing(layout.spacing);
        frame.back().setUnit(layout.unit);
      }
    }
    const std::size_t perC = layout.format.samples;
    const std::size_t total = scene.entries.size();
    for (std::size_t i = 0; i < total; ++i) {
      const Entry& e = *scene.entries[i];
      const std::vector<std::byte> pixels = decodeSubblock(file, e, layout.format, options);
      const std::size_t t = static_cast<std::size_t>(e.t - layout.t.first);
      const std::size_t c = static_cast<std::size_t>(e.c - layout.c.first);
      std::vector<Volume*> targets;
      for (std::size_t k = 0; k < perC; ++k)
        targets.push_back(&volumes[t][c * perC + k]);
      placeTile(layout, scene, e, pixels, targets, static_cast<std::size_t>(e.z - layout.z.first));
      if (options.progress &&
          !options.progress(static_cast<double>(i + 1) / static_cast<double>(total)))
        throw Error(ErrorCode::Cancelled, path, "reading was stopped");
    }
    for (std::size_t t = 0; t < frames; ++t) {
      for (std::size_t c = 0; c < channels; ++c)
        dataset.setVolume(c, t, std::move(volumes[t][c]));
    }
    dataset.setReader("czi");
    dataset.setSeries(scene.name);
    return dataset;
  }
};

}  // namespace

std::unique_ptr<Reader> makeCziReader() {
  return std::make_unique<CziReader>();
}

}  // namespace fluxel

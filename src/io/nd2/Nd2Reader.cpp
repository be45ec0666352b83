// Nikon ND2 reader (NIS-Elements; the chunk-map format of ND2 versions 2 and 3).
//
// The file is a sequence of chunks. Each starts with uint32 magic 0x0ABECEDA, uint32 name
// length, uint64 data length, then the name (e.g. "ImageDataSeq|0!", padded with NULs) and the
// data. The file ends with "ND2 CHUNK MAP SIGNATURE 0000001!" and the uint64 offset of the
// chunk map, itself a chunk ("ND2 FILEMAP SIGNATURE NAME 0001!") listing every chunk as its
// name (up to and including '!') followed by uint64 offset and uint64 size.
//
// What is read:
// - ImageAttributesLV! (ImageAttributes! in version 2): width, height, the components per
//   pixel (uiComp, the channels interleaved in each pixel), bits per component in memory and
//   significant, the sequence count (frames stored), the row stride (uiWidthBytes, which may
//   be padded) and the compression (eCompression: 0 lossless zlib, 1 lossy, 2 none).
// - ImageCalibrationLV|0!: dCalibration, the pixel size in µm.
// - ImageMetadataLV!: the experiment, a nest of loops outermost first (eType 1 time, 8 time
//   in phases, 2 stage positions, 4 Z stack, 6 spectral). The sequence index of a frame
//   counts through the loops as through mixed-radix digits, the outermost most significant.
//   Time loops give time points, the XY loop gives the series (one per position, named from
//   the loop's point names, else "Position N"), the Z loop the planes and its dZStep the z
//   spacing. A spectral loop adds nothing: its channels are the components of each pixel.
//   Other loops of more than one step are read as time points, with a note.
// - ImageMetadataSeqLV|0!: the channel names (sPicturePlanes/sPlaneNew/aN/sDescription) and
//   colours (uiColor, 0xBBGGRR).
// - ImageDataSeq|N!: frame N, 8 bytes of time stamp then `height` rows of `uiWidthBytes`,
//   each pixel uiComp components of 8, 16 or 32 bits, or the same compressed with zlib.
// The metadata chunks are in Nikon's binary variant encoding ("CLx Lite": typed items, each a
// type byte, a name length, the UTF-16 name and the value; a level holds its items and a table
// of their offsets) or, in older files, in its XML encoding; both are parsed into one tree.
//
// Rules chosen: 8 bits → UInt8, 16 bits → UInt16 (values as stored, whatever the significant
// bits), 32 bits → Float32. Planes are read in the order they were stored, also where the Z
// loop says it ran top to bottom (a note says so). A file whose experiment plans more frames
// than it holds is read as far as whole outermost steps go (an acquisition stopped early).
//
// Refused: files of the older JPEG 2000 kind (they start with the JP2 signature), lossy
// compressed frames, bit depths other than 8, 16 and 32, a missing chunk map (a file cut
// short: Error(Truncated)) and a chunk map or chunk that points at anything but a chunk
// (Error(Corrupt)).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <pugixml.hpp>

#include "core/Error.h"
#include "io/BinaryFile.h"
#include "io/Codecs.h"
#include "io/MemoryBudget.h"
#include "io/Readers.h"

namespace fluxel {
namespace {

namespace fs = std::filesystem;

constexpr std::uint32_t kChunkMagic = 0x0ABECEDA;
constexpr std::string_view kMapSignature = "ND2 CHUNK MAP SIGNATURE 0000001!";
constexpr std::string_view kMapName = "ND2 FILEMAP SIGNATURE NAME 0001!";
constexpr std::array<unsigned char, 4> kNd2Magic = {0xDA, 0xCE, 0xBE, 0x0A};
constexpr std::array<unsigned char, 8> kJp2Magic = {0x00, 0x00, 0x00, 0x0C, 0x6A, 0x50, 0x20, 0x20};

bool startsWith(std::span<const std::byte> head, std::span<const unsigned char> magic) {
  return head.size() >= magic.size() && std::memcmp(head.data(), magic.data(), magic.size()) == 0;
}

std::string lowerExtension(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// `value` as an integer of type T, or nullopt unless it is finite and within T's range (a
// number of the file converted any other way is undefined behaviour).
template <typename T>
std::optional<T> integerOf(double value) {
  if (!std::isfinite(value) ||
      !(value > static_cast<double>(std::numeric_limits<T>::min()) - 1.0) ||
      !(value < static_cast<double>(std::numeric_limits<T>::max()) + 1.0))
    return std::nullopt;
  return static_cast<T>(value);
}

// ---------------------------------------------------------------------------------------------
// The metadata tree: what the binary and the XML variant encodings both hold.

struct Node {
  enum class Kind { Level, Number, Text, Bytes };
  std::string name;
  Kind kind = Kind::Level;
  double number = 0;
  std::string text;  // of Text; the raw bytes of Bytes
  std::vector<Node> children;

  const Node* child(std::string_view n) const {
    for (const Node& c : children) {
      if (c.name == n)
        return &c;
    }
    return nullptr;
  }
  const Node* level(std::string_view n) const {
    const Node* c = child(n);
    return c && c->kind == Kind::Level ? c : nullptr;
  }
  std::optional<double> num(std::string_view n) const {
    const Node* c = child(n);
    if (!c || c->kind != Kind::Number)
      return std::nullopt;
    return c->number;
  }
  double num(std::string_view n, double fallback) const { return num(n).value_or(fallback); }
  std::string str(std::string_view n) const {
    const Node* c = child(n);
    return c && c->kind == Kind::Text ? c->text : std::string();
  }
};

constexpr int kMaxDepth = 64;
// Channels (components of a pixel) and stage positions a file may have; the lists of them are
// built before any voxel is read.
constexpr std::size_t kMaxChannels = 65536;
constexpr std::size_t kMaxPositions = 65536;

// The binary ("CLx Lite") encoding: the items of `block`, which starts at byte `base` of the
// chunk. Each level is parsed from its own span, so no item of a level reaches past the level.
void parseLite(std::span<const std::byte> block, std::size_t base, int depth,
               std::vector<Node>& out, const fs::path& file, const std::string& what) {
  if (depth > kMaxDepth)
    throw Error(ErrorCode::Corrupt, file,
                what + " nests its items deeper than " + std::to_string(kMaxDepth) + " levels");
  ByteReader r(block, file, what);
  const std::size_t end = block.size();
  while (r.position() < end) {
    const std::size_t start = r.position();
    const std::uint8_t type = r.u8();
    const std::uint8_t nameLength = r.u8();
    Node node;
    node.name = r.utf16(nameLength);
    while (!node.name.empty() && node.name.back() == '\0')
      node.name.pop_back();
    node.kind = Node::Kind::Number;
    switch (type) {
      case 1:
        node.number = r.u8() != 0 ? 1 : 0;
        break;
      case 2:
        node.number = r.i32();
        break;
      case 3:
        node.number = r.u32();
        break;
      case 4:
        node.number = static_cast<double>(r.i64());
        break;
      case 5:
      case 7:  // a pointer stored as a number
        node.number = static_cast<double>(r.u64());
        break;
      case 6:
        node.number = r.f64();
        break;
      case 8: {
        node.kind = Node::Kind::Text;
        std::vector<std::byte> units;
        for (std::uint16_t u = r.u16(); u != 0; u = r.u16()) {
          units.push_back(static_cast<std::byte>(u & 0xFF));
          units.push_back(static_cast<std::byte>(u >> 8));
        }
        node.text = utf16ToUtf8(units);
        break;
      }
      case 9: {
        node.kind = Node::Kind::Bytes;
        const std::uint64_t size = r.u64();
        if (size > r.remaining())
          throw Error(ErrorCode::Corrupt, file,
                      what + ": the byte array \"" + node.name + "\" at byte " +
                          std::to_string(base + start) + " claims " + std::to_string(size) +
                          " bytes, more than is left of the level or chunk holding it");
        const auto bytes = r.bytes(static_cast<std::size_t>(size));
        node.text.assign(reinterpret_cast<const char*>(bytes.data()), bytes.size());
        break;
      }
      case 11: {
        node.kind = Node::Kind::Level;
        const std::uint32_t count = r.u32();
        const std::uint64_t length = r.u64();
        if (length < r.position() - start || length > end - start)
          throw Error(ErrorCode::Corrupt, file,
                      what + ": the level \"" + node.name + "\" at byte " +
                          std::to_string(base + start) + " says it takes " +
                          std::to_string(length) + " bytes, which do not fit in the chunk");
        const std::size_t levelEnd = start + static_cast<std::size_t>(length);
        const std::size_t itemsAt = r.position();
        parseLite(block.subspan(itemsAt, levelEnd - itemsAt), base + itemsAt, depth + 1,
                  node.children, file, what);
        r.seek(levelEnd);
        // The table of the items' offsets follows; it is not needed.
        if (static_cast<std::uint64_t>(count) * 8 > end - levelEnd)
          throw Error(ErrorCode::Corrupt, file,
                      what + ": the offset table of the level \"" + node.name +
                          "\" runs past the end of its block");
        r.skip(static_cast<std::size_t>(count) * 8);
        break;
      }
      case 76:
        // A compressed item of unknown expanded size; it takes the rest of its block.
        node.kind = Node::Kind::Bytes;
        r.seek(end);
        break;
      default:
        throw Error(ErrorCode::Corrupt, file,
                    what + ": unknown item type " + std::to_string(type) + " at byte " +
                        std::to_string(base + start));
    }
    out.push_back(std::move(node));
  }
}

// The XML encoding: elements named as the items, with runtype and value attributes.
void fromXml(const pugi::xml_node& element, Node& node, int depth) {
  node.name = element.name();
  const std::string runtype = element.attribute("runtype").as_string();
  const pugi::xml_attribute value = element.attribute("value");
  if (value && runtype != "CLxListVariant") {
    if (runtype == "CLxStringW" || runtype == "unknown" || runtype.empty()) {
      node.kind = Node::Kind::Text;
      node.text = value.as_string();
    } else if (runtype == "CLxByteArray") {
      node.kind = Node::Kind::Bytes;
      node.text = value.as_string();
    } else if (runtype == "bool") {
      node.kind = Node::Kind::Number;
      const std::string v = value.as_string();
      node.number = v == "true" || v == "TRUE" || v == "True" || v == "1" ? 1 : 0;
    } else {
      node.kind = Node::Kind::Number;
      node.number = value.as_double();
    }
    return;
  }
  node.kind = Node::Kind::Level;
  if (depth > kMaxDepth)
    return;
  for (const pugi::xml_node& c : element.children()) {
    if (c.type() != pugi::node_element)
      continue;
    Node child;
    fromXml(c, child, depth + 1);
    node.children.push_back(std::move(child));
  }
}

Node parseVariant(std::span<const std::byte> data, const fs::path& file, const std::string& what) {
  Node root;
  root.kind = Node::Kind::Level;
  const bool xml = !data.empty() && (static_cast<char>(data[0]) == '<' ||
                                     static_cast<unsigned char>(data[0]) == 0xEF);
  if (xml) {
    std::size_t size = data.size();
    while (size > 0 && data[size - 1] == std::byte{0})  // padding after the text
      --size;
    pugi::xml_document doc;
    const pugi::xml_parse_result parsed = doc.load_buffer(data.data(), size);
    if (!parsed)
      throw Error(ErrorCode::Corrupt, file,
                  what + " holds XML that does not parse (" + parsed.description() + " at byte " +
                      std::to_string(parsed.offset) + ")");
    fromXml(doc.document_element(), root, 0);
    return root;
  }
  parseLite(data, 0, 0, root.children, file, what);
  return root;
}

// The level named `name` at the top of a chunk's tree (the XML encoding wraps it in a
// <variant> and sometimes in a list item), or the tree itself.
const Node& topLevel(const Node& root, std::string_view name) {
  const Node* node = &root;
  for (int i = 0; i < 4; ++i) {
    if (const Node* c = node->level(name))
      return *c;
    if (node->children.size() == 1 && node->children[0].kind == Node::Kind::Level)
      node = &node->children[0];
    else
      break;
  }
  return *node;
}

// ---------------------------------------------------------------------------------------------
// Chunks.

struct ChunkRef {
  std::uint64_t offset = 0;
  std::uint64_t size = 0;
};

class ChunkFile {
 public:
  explicit ChunkFile(const fs::path& path) : file_(path) { readMap(); }

  const BinaryFile& file() const { return file_; }
  const fs::path& path() const { return file_.path(); }
  bool has(const std::string& name) const { return map_.count(name) > 0; }
  int version() const { return version_; }

  // The data of chunk `name` (its header checked): offset and length.
  std::pair<std::uint64_t, std::uint64_t> locate(const std::string& name) const {
    const auto it = map_.find(name);
    if (it == map_.end())
      throw Error(ErrorCode::Corrupt, path(), "the chunk map lists no chunk " + name);
    return locateAt(it->second.offset, name);
  }
  std::vector<std::byte> read(const std::string& name) const {
    const auto [offset, length] = locate(name);
    return file_.bytes(offset, length, "chunk " + name);
  }
  // The first of `names` the file has, parsed as metadata; nullopt when it has none.
  std::optional<Node> metadata(std::initializer_list<const char*> names) const {
    for (const char* name : names) {
      if (has(name)) {
        const std::vector<std::byte> data = read(name);
        return parseVariant(data, path(), std::string("chunk ") + name);
      }
    }
    return std::nullopt;
  }

 private:
  std::pair<std::uint64_t, std::uint64_t> locateAt(std::uint64_t offset,
                                                   const std::string& name) const {
    std::array<std::byte, 16> header{};
    file_.read(offset, header, "the header of chunk " + name);
    ByteReader r(header, path(), "chunk header");
    const std::uint32_t magic = r.u32();
    const std::uint32_t nameLength = r.u32();
    const std::uint64_t length = r.u64();
    if (magic != kChunkMagic)
      throw Error(ErrorCode::Corrupt, path(),
                  "the chunk map places chunk " + name + " at offset " + std::to_string(offset) +
                      ", but no chunk starts there (the chunk map is damaged)");
    const std::uint64_t data = offset + 16 + nameLength;
    if (nameLength < name.size() || data > file_.size() || length > file_.size() - data)
      throw Error(ErrorCode::Truncated, path(),
                  "chunk " + name + " at offset " + std::to_string(offset) + " (" +
                      std::to_string(length) + " bytes) lies past the end of the file (" +
                      std::to_string(file_.size()) + " bytes)");
    std::vector<std::byte> stored = file_.bytes(offset + 16, name.size(), "the name of a chunk");
    if (std::memcmp(stored.data(), name.data(), name.size()) != 0) {
      std::string found(reinterpret_cast<const char*>(stored.data()), stored.size());
      for (char& c : found) {
        if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126)
          c = '?';
      }
      throw Error(ErrorCode::Corrupt, path(),
                  "the chunk map places chunk " + name + " at offset " + std::to_string(offset) +
                      ", but the chunk there is named \"" + found +
                      "\" (the chunk map is damaged)");
    }
    return {data, length};
  }

  void readMap() {
    const fs::path& p = path();
    const std::uint64_t size = file_.size();
    std::array<std::byte, 16> head{};
    if (size < head.size())
      throw Error(
          ErrorCode::Truncated, p,
          "the file holds only " + std::to_string(size) + " bytes, too few for an ND2 file");
    file_.read(0, head, "the file header");
    const auto* h = reinterpret_cast<const unsigned char*>(head.data());
    if (std::memcmp(h, kJp2Magic.data(), kJp2Magic.size()) == 0)
      throw Error(ErrorCode::Unsupported, p,
                  "an ND2 file of the older JPEG 2000 kind; this version reads only the "
                  "chunk-map ND2 files of NIS-Elements 4 and later. Export it as OME-TIFF from "
                  "NIS-Elements or Fiji (Bio-Formats)");
    if (std::memcmp(h, kNd2Magic.data(), kNd2Magic.size()) != 0)
      throw Error(ErrorCode::UnknownFormat, p, "the file does not start as an ND2 file does");
    readVersion();
    const std::uint64_t tail = kMapSignature.size() + 8;
    std::vector<std::byte> end;
    if (size >= tail)
      end = file_.bytes(size - tail, tail, "the chunk map signature");
    if (end.empty() || std::memcmp(end.data(), kMapSignature.data(), kMapSignature.size()) != 0)
      throw Error(ErrorCode::Truncated, p,
                  "the file ends at byte " + std::to_string(size) +
                      " without the chunk map that closes every ND2 file (\"" +
                      std::string(kMapSignature) +
                      "\"): the file was cut short, or it is still being written");
    std::uint64_t mapOffset = 0;
    std::memcpy(&mapOffset, end.data() + kMapSignature.size(), 8);
    if (mapOffset >= size - tail)
      throw Error(ErrorCode::Corrupt, p,
                  "the chunk map is said to start at offset " + std::to_string(mapOffset) +
                      ", past the end of the file (" + std::to_string(size) +
                      " bytes): the chunk map is damaged");
    std::array<std::byte, 4> magic{};
    file_.read(mapOffset, magic, "the chunk map");
    if (std::memcmp(magic.data(), &kChunkMagic, 4) != 0)
      throw Error(ErrorCode::Corrupt, p,
                  "the end of the file places the chunk map at offset " +
                      std::to_string(mapOffset) +
                      ", but no chunk starts there: the chunk map is damaged");
    const auto [data, length] = locateAt(mapOffset, std::string(kMapName));
    const std::vector<std::byte> map = file_.bytes(data, length, "the chunk map");
    const auto* bytes = reinterpret_cast<const char*>(map.data());
    std::size_t at = 0;
    while (at < map.size()) {
      const void* bang = std::memchr(bytes + at, '!', std::min<std::size_t>(map.size() - at, 4096));
      if (!bang)
        throw Error(ErrorCode::Corrupt, p,
                    "the chunk map holds an entry at byte " + std::to_string(at) +
                        " without a name ending in '!' (the chunk map is damaged)");
      const std::size_t nameEnd = static_cast<const char*>(bang) - bytes + 1;
      std::string name(bytes + at, nameEnd - at);
      if (name == kMapSignature)
        break;
      if (map.size() - nameEnd < 16)
        throw Error(
            ErrorCode::Corrupt, p,
            "the chunk map ends inside its entry for " + name + " (the chunk map is damaged)");
      ChunkRef ref;
      std::memcpy(&ref.offset, bytes + nameEnd, 8);
      std::memcpy(&ref.size, bytes + nameEnd + 8, 8);
      map_[std::move(name)] = ref;
      at = nameEnd + 16;
    }
    if (map_.empty())
      throw Error(ErrorCode::Corrupt, p, "the chunk map lists no chunks");
  }

  // "Ver3.0" in the data of the first chunk.
  void readVersion() {
    std::array<std::byte, 16> header{};
    file_.read(0, header, "the file header");
    ByteReader r(header, path(), "the file header");
    r.skip(4);
    const std::uint32_t nameLength = r.u32();
    const std::uint64_t length = r.u64();
    if (nameLength > 256 || length > 256 || 16 + nameLength + length > file_.size())
      return;
    const auto data = file_.bytes(16 + nameLength, length, "the file version");
    const std::string text(reinterpret_cast<const char*>(data.data()), data.size());
    if (text.starts_with("Ver") && text.size() >= 4 && text[3] >= '0' && text[3] <= '9')
      version_ = text[3] - '0';
  }

  BinaryFile file_;
  std::map<std::string, ChunkRef> map_;
  int version_ = 0;
};

// ---------------------------------------------------------------------------------------------
// What the metadata says.

enum class Axis { Time, Position, Z };

struct Loop {
  Axis axis = Axis::Time;
  std::size_t count = 1;
};

struct Layout {
  std::size_t width = 0, height = 0, components = 0, bytesPerComponent = 0;
  std::size_t rowBytes = 0, sequenceCount = 0;
  bool zlib = false;
  VoxelType type = VoxelType::UInt8;
  std::vector<Loop> loops;  // outermost first
  std::size_t frames = 1, planes = 1, positions = 1;
  glm::dvec3 spacing{1.0};
  std::string unit;
  std::vector<ChannelInfo> channels;  // one per component
  std::vector<std::string> positionNames;
  std::vector<std::string> notes;

  std::size_t frameBytes() const { return rowBytes * height; }

  // The sequence index of plane z of time point t at position p.
  std::size_t sequenceIndex(std::size_t p, std::size_t t, std::size_t z) const {
    std::size_t values[3] = {t, p, z};
    std::size_t index = 0, stride = 1;
    for (auto loop = loops.rbegin(); loop != loops.rend(); ++loop) {
      std::size_t& v = values[static_cast<int>(loop->axis)];
      index += (v % loop->count) * stride;
      v /= loop->count;
      stride *= loop->count;
    }
    return index;
  }
};

std::string plural(std::size_t n, const std::string& word) {
  return std::to_string(n) + " " + word + (n == 1 ? "" : "s");
}

// Valid flags of a list (pItemValid, pPeriodValid): a level of numbers or a byte array.
std::vector<bool> validFlags(const Node* node) {
  std::vector<bool> flags;
  if (!node)
    return flags;
  if (node->kind == Node::Kind::Bytes) {
    for (char c : node->text)
      flags.push_back(c != 0);
  } else if (node->kind == Node::Kind::Level) {
    for (const Node& c : node->children)
      flags.push_back(c.kind == Node::Kind::Number && c.number != 0);
  }
  return flags;
}

std::size_t countOf(double value) {
  return value > 0 && value < 1e12 ? static_cast<std::size_t>(value) : 0;
}

void readLoops(const Node& experiment, Layout& layout, const fs::path& path, int depth) {
  if (depth > 16)
    return;
  const int type = integerOf<int>(experiment.num("eType", 0)).value_or(0);
  const Node* pars = experiment.level("uLoopPars");
  if (pars && pars->children.size() == 1 && pars->children[0].name == "i0000000000" &&
      pars->children[0].kind == Node::Kind::Level)
    pars = &pars->children[0];
  if (pars) {
    std::size_t count = countOf(pars->num("uiCount", 0));
    std::optional<Axis> axis;
    if (type == 1) {
      axis = Axis::Time;
    } else if (type == 8) {
      axis = Axis::Time;
      count = 0;
      const std::vector<bool> valid = validFlags(pars->child("pPeriodValid"));
      if (const Node* periods = pars->level("pPeriod")) {
        for (std::size_t i = 0; i < periods->children.size(); ++i) {
          if (i < valid.size() && !valid[i])
            continue;
          if (periods->children[i].kind == Node::Kind::Level)
            count += countOf(periods->children[i].num("uiCount", 0));
        }
      }
    } else if (type == 2) {
      axis = Axis::Position;
      const std::vector<bool> valid = validFlags(experiment.child("pItemValid"));
      if (const Node* points = pars->level("Points")) {
        std::vector<std::string> names;
        for (std::size_t i = 0; i < points->children.size(); ++i) {
          if (i < valid.size() && !valid[i])
            continue;
          const Node& point = points->children[i];
          std::string name = point.str("pPosName");
          if (name.empty())
            name = point.str("dPosName");
          names.push_back(name);
        }
        count = names.size();
        layout.positionNames = std::move(names);
      }
    } else if (type == 4) {
      axis = Axis::Z;
      double step = std::abs(pars->num("dZStep", 0));
      if (step == 0 && count > 1)
        step = std::abs(pars->num("dZHigh", 0) - pars->num("dZLow", 0)) /
               static_cast<double>(count - 1);
      if (step > 0)
        layout.spacing.z = step;
      if (pars->num("iType", 0) >= 4)
        layout.notes.push_back(
            "the Z stack was recorded top to bottom; its planes are read in the order they "
            "were stored");
    } else if (type == 6) {
      // A spectral loop: its channels are the components of each pixel.
    } else if (count > 1) {
      axis = Axis::Time;
      layout.notes.push_back("a loop of the experiment of a kind this reader does not know (type " +
                             std::to_string(type) + ", " + std::to_string(count) +
                             " steps) is read as time points");
    }
    if (axis && count > 0)
      layout.loops.push_back({*axis, count});
  }
  if (const Node* next = experiment.level("ppNextLevelEx")) {
    for (const Node& child : next->children) {
      if (child.kind == Node::Kind::Level) {
        const Node& inner = topLevel(child, "SLxExperiment");
        readLoops(inner, layout, path, depth + 1);
        break;
      }
    }
  }
}

std::size_t attribute(const Node& attributes, const char* name, const fs::path& path) {
  const std::optional<double> value = attributes.num(name);
  if (!value)
    throw Error(ErrorCode::Corrupt, path,
                std::string("the image attributes give no ") + name + " (ImageAttributes chunk)");
  if (!(*value >= 0 && *value < 1e12))
    throw Error(ErrorCode::Corrupt, path,
                std::string("the image attributes give ") + name + " = " + std::to_string(*value) +
                    ", which no image has");
  return static_cast<std::size_t>(*value);
}

Layout describe(const ChunkFile& chunks) {
  const fs::path& path = chunks.path();
  Layout layout;
  const std::optional<Node> attributesTree =
      chunks.metadata({"ImageAttributesLV!", "ImageAttributes!"});
  if (!attributesTree)
    throw Error(ErrorCode::Corrupt, path,
                "the file has no image attributes (no ImageAttributesLV! chunk in the chunk map)");
  const Node& attributes = topLevel(*attributesTree, "SLxImageAttributes");
  layout.width = attribute(attributes, "uiWidth", path);
  layout.height = attribute(attributes, "uiHeight", path);
  layout.components = attribute(attributes, "uiComp", path);
  const std::size_t bits = attribute(attributes, "uiBpcInMemory", path);
  const std::size_t significant = countOf(attributes.num("uiBpcSignificant", 0));
  layout.sequenceCount = attribute(attributes, "uiSequenceCount", path);
  layout.rowBytes = countOf(attributes.num("uiWidthBytes", 0));
  if (layout.width == 0 || layout.height == 0 || layout.components == 0 ||
      layout.sequenceCount == 0)
    throw Error(ErrorCode::Corrupt, path,
                "the image attributes say " + std::to_string(layout.width) + "×" +
                    std::to_string(layout.height) + " pixels of " +
                    std::to_string(layout.components) + " components in " +
                    std::to_string(layout.sequenceCount) + " frames: there is no image");
  if (layout.components > kMaxChannels)
    throw Error(ErrorCode::Unsupported, path,
                "the image attributes give " + std::to_string(layout.components) +
                    " components per pixel; this reader reads at most " +
                    std::to_string(kMaxChannels) + " channels");
  if (bits == 8) {
    layout.type = VoxelType::UInt8;
  } else if (bits == 16) {
    layout.type = VoxelType::UInt16;
  } else if (bits == 32) {
    layout.type = VoxelType::Float32;
  } else {
    throw Error(ErrorCode::Unsupported, path,
                "the pixels have " + std::to_string(bits) +
                    " bits per component; this reader reads 8, 16 and 32");
  }
  layout.bytesPerComponent = bits / 8;
  if (significant > 0 && significant < bits && layout.type != VoxelType::Float32)
    layout.notes.push_back(std::to_string(significant) + " of the " + std::to_string(bits) +
                           " bits of each voxel are significant; values are read as stored");
  const std::size_t pixelBytes = checkedItemBytes(path, layout.components, layout.bytesPerComponent,
                                                  "components of a pixel", SIZE_MAX);
  const std::size_t minRow =
      checkedItemBytes(path, layout.width, pixelBytes, "bytes of a row", SIZE_MAX);
  if (layout.rowBytes == 0)
    layout.rowBytes = minRow;
  if (layout.rowBytes < minRow)
    throw Error(ErrorCode::Inconsistent, path,
                "the image attributes give rows of " + std::to_string(layout.rowBytes) +
                    " bytes, but " + std::to_string(layout.width) + " pixels of " +
                    std::to_string(pixelBytes) + " bytes take " + std::to_string(minRow));
  checkedItemBytes(path, layout.rowBytes, layout.height, "bytes of a frame", SIZE_MAX);
  const double compressionValue = attributes.num("eCompression", 2);
  const std::optional<int> compressionCode = integerOf<int>(compressionValue);
  if (!compressionCode)
    throw Error(ErrorCode::Corrupt, path,
                "the image attributes give the compression as " + std::to_string(compressionValue) +
                    ", which is no compression code");
  const int compression = *compressionCode;
  if (compression == 1)
    throw Error(ErrorCode::Unsupported, path,
                "the frames are stored with lossy (JPEG) compression, which this reader does not "
                "decode; export the file as OME-TIFF from NIS-Elements");
  layout.zlib = compression == 0;
  layout.notes.push_back(layout.zlib ? "the frames are compressed losslessly (zlib)"
                                     : "the frames are stored uncompressed");

  // Channels.
  std::vector<ChannelInfo> planes;
  if (const std::optional<Node> meta =
          chunks.metadata({"ImageMetadataSeqLV|0!", "ImageMetadataSeq|0!"})) {
    const Node& picture = topLevel(*meta, "SLxPictureMetadata");
    if (const Node* pp = picture.level("sPicturePlanes")) {
      const Node* list = pp->level("sPlaneNew");
      if (!list)
        list = pp->level("sPlane");
      if (list) {
        for (const Node& plane : list->children) {
          if (plane.kind != Node::Kind::Level)
            continue;
          ChannelInfo info(plane.str("sDescription"));
          const std::optional<double> stored = plane.num("uiColor");
          // A colour stored as a signed number (−1 for white) keeps its low 24 bits.
          const std::optional<std::int64_t> color =
              stored ? integerOf<std::int64_t>(*stored) : std::nullopt;
          if (color) {
            const auto c = static_cast<std::uint32_t>(*color & 0xFFFFFF);
            info.color = glm::vec3(static_cast<float>(c & 0xFF) / 255.0f,
                                   static_cast<float>((c >> 8) & 0xFF) / 255.0f,
                                   static_cast<float>((c >> 16) & 0xFF) / 255.0f);
          }
          planes.push_back(std::move(info));
        }
      }
    }
  }
  if (!planes.empty() && planes.size() == layout.components) {
    layout.channels = std::move(planes);
  } else if (planes.size() == 1 && layout.components == 3) {
    const char* names[3] = {"red", "green", "blue"};
    for (int c = 0; c < 3; ++c) {
      glm::vec3 color(0.0f);
      color[c] = 1.0f;
      layout.channels.emplace_back(
          (planes[0].name.empty() ? std::string() : planes[0].name + " ") + names[c], color);
    }
    layout.notes.push_back("the colour (RGB) image is read as 3 channels");
  } else {
    for (std::size_t c = 0; c < layout.components; ++c)
      layout.channels.emplace_back("Channel " + std::to_string(c + 1));
    if (!planes.empty())
      layout.notes.push_back("the file describes " + plural(planes.size(), "channel") +
                             " but its pixels have " + std::to_string(layout.components) +
                             " components; channels are named by number");
  }
  for (std::size_t c = 0; c < layout.channels.size(); ++c) {
    if (layout.channels[c].name.empty())
      layout.channels[c].name = "Channel " + std::to_string(c + 1);
  }
  if (layout.components > 1)
    layout.notes.push_back("the " + plural(layout.components, "channel") +
                           " are interleaved in each pixel");

  // Pixel size.
  if (const std::optional<Node> calibration =
          chunks.metadata({"ImageCalibrationLV|0!", "ImageCalibration|0!"})) {
    const double um = topLevel(*calibration, "SLxCalibration").num("dCalibration", 0);
    if (um > 0 && std::isfinite(um)) {
      layout.spacing.x = layout.spacing.y = um;
      layout.unit = "µm";
    }
  }

  // The experiment's loops.
  if (const std::optional<Node> experiment =
          chunks.metadata({"ImageMetadataLV!", "ImageMetadata!"}))
    readLoops(topLevel(*experiment, "SLxExperiment"), layout, path, 0);
  std::size_t planned = 1;
  for (const Loop& loop : layout.loops) {
    if (planned > SIZE_MAX / loop.count)
      throw Error(ErrorCode::Corrupt, path,
                  "the experiment's loops plan more frames than any file holds");
    planned *= loop.count;
  }
  if (layout.loops.empty() || (planned == 1 && layout.sequenceCount > 1)) {
    layout.loops = {{Axis::Time, layout.sequenceCount}};
    if (layout.sequenceCount > 1)
      layout.notes.push_back("the file describes no experiment; its " +
                             plural(layout.sequenceCount, "frame") + " are read as time points");
  } else if (planned != layout.sequenceCount) {
    const std::size_t inner = planned / layout.loops.front().count;
    if (planned > layout.sequenceCount && layout.sequenceCount >= inner) {
      const std::size_t steps = layout.sequenceCount / inner;
      layout.notes.push_back("the experiment planned " + std::to_string(planned) +
                             " frames but the file holds " + std::to_string(layout.sequenceCount) +
                             " (stopped early): " + std::to_string(steps) + " of " +
                             std::to_string(layout.loops.front().count) +
                             " steps of the outermost loop are read");
      layout.loops.front().count = steps;
    } else {
      throw Error(ErrorCode::Inconsistent, path,
                  "the experiment's loops make " + std::to_string(planned) +
                      " frames, but the image attributes count " +
                      std::to_string(layout.sequenceCount));
    }
  }
  std::size_t* sizes[3] = {&layout.frames, &layout.positions, &layout.planes};
  for (const Loop& loop : layout.loops)
    *sizes[static_cast<int>(loop.axis)] *= loop.count;
  if (layout.positions > kMaxPositions)
    throw Error(ErrorCode::Unsupported, path,
                "the experiment's loops make " + std::to_string(layout.positions) +
                    " stage positions; this reader reads at most " + std::to_string(kMaxPositions));
  if (layout.planes > 1 && layout.spacing.z == 1.0 && !layout.unit.empty())
    layout.notes.push_back("the Z loop gives no step; the z spacing is 1 µm");
  if (layout.positionNames.size() != layout.positions)
    layout.positionNames.assign(layout.positions, std::string());
  for (std::size_t p = 0; p < layout.positions; ++p) {
    if (layout.positionNames[p].empty())
      layout.positionNames[p] = "Position " + std::to_string(p + 1);
  }
  if (layout.frames > 1 || layout.planes > 1) {
    std::string order;
    for (const Loop& loop : layout.loops) {
      if (!order.empty())
        order += ", ";
      order += loop.axis == Axis::Time ? "time" : loop.axis == Axis::Z ? "z" : "position";
    }
    layout.notes.push_back(
        "the " + plural(layout.sequenceCount, "frame") + " are read as " +
        (layout.positions > 1 ? plural(layout.positions, "position") + " × " : std::string()) +
        plural(layout.frames, "time point") + " × " + plural(layout.planes, "z plane") +
        " (loops outermost first: " + order + ")");
  }
  return layout;
}

// ---------------------------------------------------------------------------------------------
// Frames.

template <typename T>
void spread(const std::byte* frame, const Layout& layout, std::size_t z,
            std::vector<Volume>& volumes) {
  const std::size_t w = layout.width, h = layout.height, n = layout.components;
  for (std::size_t c = 0; c < n; ++c) {
    T* out = volumes[c].voxels<T>().data() + z * w * h;
    for (std::size_t y = 0; y < h; ++y) {
      const std::byte* row = frame + y * layout.rowBytes;
      for (std::size_t x = 0; x < w; ++x)
        std::memcpy(out + y * w + x, row + (x * n + c) * sizeof(T), sizeof(T));
    }
  }
}

// Reads frame `index` into plane `z` of the channels' volumes; `buffer` is reused.
void readPlane(const ChunkFile& chunks, const Layout& layout, std::size_t index, std::size_t z,
               std::vector<Volume>& volumes, std::vector<std::byte>& buffer) {
  const std::string name = "ImageDataSeq|" + std::to_string(index) + "!";
  if (!chunks.has(name))
    throw Error(ErrorCode::Truncated, chunks.path(),
                "frame " + std::to_string(index + 1) + " of " +
                    std::to_string(layout.sequenceCount) + " (chunk " + name +
                    ") is missing from the chunk map");
  const auto [offset, length] = chunks.locate(name);
  const std::size_t bytes = layout.frameBytes();
  if (length < 8 || (!layout.zlib && length - 8 < bytes))
    throw Error(ErrorCode::Inconsistent, chunks.path(),
                "chunk " + name + " holds " + std::to_string(length) + " bytes, but a frame of " +
                    std::to_string(layout.height) + " rows of " + std::to_string(layout.rowBytes) +
                    " bytes takes " + std::to_string(bytes) + " after its 8-byte time stamp");
  if (layout.zlib && static_cast<double>(bytes) > static_cast<double>(length - 8) * 1032.0)
    throw Error(ErrorCode::Corrupt, chunks.path(),
                "chunk " + name + " holds " + std::to_string(length - 8) +
                    " compressed bytes, which cannot make a frame of " + std::to_string(bytes));
  buffer.resize(bytes);
  if (layout.zlib) {
    const std::vector<std::byte> packed = chunks.file().bytes(offset + 8, length - 8, name);
    decompress(Codec::Zlib, packed, buffer, chunks.path(), "frame " + std::to_string(index + 1));
  } else {
    chunks.file().read(offset + 8, buffer, name);
  }
  visitVoxelType(layout.type, [&](auto tag) {
    using T = decltype(tag);
    spread<T>(buffer.data(), layout, z, volumes);
  });
}

std::vector<Volume> readTimePoint(const ChunkFile& chunks, const Layout& layout,
                                  std::size_t position, std::size_t t,
                                  const std::function<bool(std::size_t)>& planeDone) {
  std::vector<Volume> volumes;
  const Extent extent{layout.width, layout.height, layout.planes};
  for (std::size_t c = 0; c < layout.components; ++c) {
    Volume v = Volume::allocate(layout.type, extent);
    v.setSpacing(layout.spacing);
    v.setUnit(layout.unit);
    volumes.push_back(std::move(v));
  }
  std::vector<std::byte> buffer;
  for (std::size_t z = 0; z < layout.planes; ++z) {
    readPlane(chunks, layout, layout.sequenceIndex(position, t, z), z, volumes, buffer);
    if (planeDone && !planeDone(z))
      throw Error(ErrorCode::Cancelled, chunks.path(), "reading was cancelled");
  }
  return volumes;
}

SeriesInfo seriesInfo(const Layout& layout, std::size_t position) {
  SeriesInfo info;
  info.name = layout.positionNames[position];
  info.extent = {layout.width, layout.height, layout.planes};
  info.frames = layout.frames;
  info.type = layout.type;
  info.spacing = layout.spacing;
  info.unit = layout.unit;
  info.channels = layout.channels;
  info.levels = {info.extent};
  info.notes = layout.notes;
  if (layout.unit.empty())
    info.notes.push_back("the file stores no pixel size");
  return info;
}

class Nd2Frames final : public FrameSource {
 public:
  Nd2Frames(std::shared_ptr<const ChunkFile> chunks, Layout layout, std::size_t position)
      : chunks_(std::move(chunks)), layout_(std::move(layout)), position_(position) {}
  std::vector<Volume> readFrame(std::size_t frame) const override {
    if (frame >= layout_.frames)
      throw Error(ErrorCode::InvalidArgument, chunks_->path(),
                  "there is no time point " + std::to_string(frame + 1) + " of " +
                      std::to_string(layout_.frames));
    return readTimePoint(*chunks_, layout_, position_, frame, {});
  }

 private:
  std::shared_ptr<const ChunkFile> chunks_;
  Layout layout_;
  std::size_t position_;
};

class Nd2Reader final : public Reader {
 public:
  std::string_view name() const override { return "nd2"; }

  bool probe(const ProbeInput& input) const override {
    if (input.isDirectory)
      return false;
    if (startsWith(input.head, kNd2Magic))
      return true;
    // The older JPEG 2000 kind, taken only to be refused with a clear message: other JPEG 2000
    // files are not ND2.
    return startsWith(input.head, kJp2Magic) && lowerExtension(input.path) == ".nd2";
  }

  std::vector<SeriesInfo> listSeries(const fs::path& path, const ReadOptions&) const override {
    const ChunkFile chunks(path);
    const Layout layout = describe(chunks);
    std::vector<SeriesInfo> series;
    for (std::size_t p = 0; p < layout.positions; ++p)
      series.push_back(seriesInfo(layout, p));
    return series;
  }

  std::optional<Dataset> openStreamed(const fs::path& path, const ReadOptions& options,
                                      std::size_t budget) const override {
    auto chunks = std::make_shared<const ChunkFile>(path);
    Layout layout = describe(*chunks);
    const std::size_t position = chooseSeries(path, options, layout.positionNames);
    if (layout.frames <= 1)
      return std::nullopt;
    // Two time points are kept, and one more is read, through a buffer of one frame.
    checkedByteCount(path,
                     {layout.width, layout.height, layout.planes, layout.components, 3,
                      bytesPerVoxel(layout.type)},
                     options);
    checkedByteCount(path, {layout.rowBytes, layout.height}, options);
    const FrameShape shape{layout.type,
                           {layout.width, layout.height, layout.planes},
                           layout.spacing,
                           layout.unit,
                           layout.components};
    std::vector<ChannelInfo> channels = layout.channels;
    const std::size_t frames = layout.frames;
    const std::string series = layout.positions > 1 ? layout.positionNames[position] : "";
    auto source = std::make_shared<Nd2Frames>(std::move(chunks), std::move(layout), position);
    Dataset dataset = Dataset::streamed(std::move(channels), frames, shape, source, budget);
    dataset.setSource(path.string());
    dataset.setReader("nd2");
    dataset.setSeries(series);
    return dataset;
  }

  Dataset read(const fs::path& path, const ReadOptions& options) const override {
    const ChunkFile chunks(path);
    const Layout layout = describe(chunks);
    const std::size_t position = chooseSeries(path, options, layout.positionNames);
    checkedByteCount(path,
                     {layout.width, layout.height, layout.planes, layout.components, layout.frames,
                      bytesPerVoxel(layout.type)},
                     options);
    checkedByteCount(path, {layout.rowBytes, layout.height}, options);  // the frame buffer
    Dataset dataset(layout.channels, layout.frames);
    const double total = static_cast<double>(layout.frames * layout.planes);
    for (std::size_t t = 0; t < layout.frames; ++t) {
      auto planeDone = [&](std::size_t z) {
        if (!options.progress)
          return true;
        return options.progress(static_cast<double>(t * layout.planes + z + 1) / total);
      };
      std::vector<Volume> volumes = readTimePoint(chunks, layout, position, t, planeDone);
      for (std::size_t c = 0; c < volumes.size(); ++c)
        dataset.setVolume(c, t, std::move(volumes[c]));
    }
    dataset.setSource(path.string());
    dataset.setReader("nd2");
    if (layout.positions > 1)
      dataset.setSeries(layout.positionNames[position]);
    return dataset;
  }
};

}  // namespace

std::unique_ptr<Reader> makeNd2Reader() {
  return std::make_unique<Nd2Reader>();
}

}  // namespace fluxel

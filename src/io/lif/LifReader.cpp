// Leica LIF reader (LAS AF / LAS X project files).
//
// Layout: the file opens with int32 0x70, an int32 length, byte 0x2A, an int32 count of UTF-16
// characters and the XML header in UTF-16LE. Memory blocks follow, each int32 0x70, int32
// length, byte 0x2A, its size (uint32 when the XML's LMSDataContainerHeader says Version 1,
// uint64 for Version 2), byte 0x2A, an int32 character count, the block's UTF-16 id
// ("MemBlock_233") and then its data. The block ids are mapped to file offsets by walking the
// blocks from the end of the header.
//
// Every Element of the XML tree (Element/Children/Element…) whose Data holds an Image is an
// image; it is named by its path below the root element ("TileScan_001", "Folder/Image 3").
// Images whose memory block is empty (size 0, no voxels) are left out of the series. Elements
// inside attachments (ROI sets of the hardware settings) are not images and are not visited.
//
// An image's ImageDescription gives its channels (ChannelDescription: BytesInc, the offset of
// the channel's first voxel; Resolution in bits; LUTName, the channel colour) and dimensions
// (DimensionDescription: DimID, NumberOfElements, Length with Unit, BytesInc). Every voxel's
// byte offset in the block is the channel's BytesInc plus index × BytesInc over the
// dimensions, so any stored order reads (the tile scan of PR2729 stores X Y C Z M T). Rules:
// - DimID 1, 2, 3 are x, y, z; 4 is time (frames). Spacing is |Length| / (NumberOfElements −
//   1), converted to µm; a dimension of one element has spacing 1 µm.
// - A negative z Length (a stack recorded from the top down) keeps the planes in stored order,
//   plane 0 being the first recorded (the top), with spacing |step| and a note saying so.
// - DimID 5 (emission λ) and 9 (excitation λ) are read as channels, named by their wavelength
//   (Origin + k × step), with a note. With several channels as well, channels vary fastest.
// - DimID 10 (mosaic tiles): each tile is a series of its own, "TileScan_001 tile 2", not
//   stitched: the stage positions of TileScanInfo need not agree with the pixel grid (the tiles
//   of PR2729 overlap by half a field) and flips differ between systems. The note gives the
//   tile's field (FieldX, FieldY) when the file has it; SeriesInfo::tiles stays 1.
// - An XZ scan (x and z but no y) is read as an image of x by z: the z dimension becomes the
//   image's y axis, with a note.
// - Any other dimension of more than one element is refused (Unsupported, naming it).
// - Voxels: Resolution up to 8 bits is UInt8, 9 to 16 bits UInt16, 32-bit float (DataType 1)
//   Float32; other depths, and channels of different depths in one image, are refused.
// A block that ends past the end of the file is Error(Truncated); a damaged XML header
// Error(Corrupt); strides that point outside the block Error(Inconsistent). Time series may be
// streamed, one time point at a time.

#include "io/Readers.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <pugixml.hpp>

#include "core/Error.h"
#include "io/BinaryFile.h"
#include "io/MemoryBudget.h"

namespace fluxel {
namespace {

namespace fs = std::filesystem;

constexpr std::int32_t kMagic = 0x70;
constexpr std::uint8_t kMark = 0x2A;

// A number for messages: "6.228", "0.1048".
std::string number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", value);
  return text;
}

// What the XML says about one image, and where its voxels lie in its memory block.
struct Layout {
  std::string name;  // the series name
  std::string block;
  std::uint64_t blockSize = 0;  // as the XML says
  Extent extent;
  std::size_t frames = 1;
  VoxelType type = VoxelType::UInt8;
  std::size_t sampleBytes = 1;
  glm::dvec3 spacing{1.0};
  std::vector<ChannelInfo> channels;
  std::vector<std::uint64_t> channelOffset;  // per channel read, in the block
  std::uint64_t base = 0;                    // of the tile
  std::uint64_t xInc = 0, yInc = 0, zInc = 0, tInc = 0;
  std::size_t tileCount = 1;  // of the tile scan, split into series of one tile each
  std::uint64_t tileInc = 0;
  std::vector<std::string> notes;
  // Why the image cannot be read, when it cannot (Unsupported or Inconsistent).
  std::string refusal;
  ErrorCode refusalCode = ErrorCode::Unsupported;

  std::uint64_t planeSpan() const {
    return (extent.x - 1) * xInc + (extent.y - 1) * yInc + sampleBytes;
  }
};

struct Dimension {
  int id = 0;
  std::size_t count = 1;
  double origin = 0;
  double length = 0;
  std::string unit;
  std::uint64_t inc = 0;
};

double toMicron(const fs::path& path, const std::string& name, const std::string& unit) {
  if (unit.empty() || unit == "m")
    return 1e6;
  if (unit == "mm")
    return 1e3;
  if (unit == "um" || unit == "µm")
    return 1.0;
  if (unit == "nm")
    return 1e-3;
  throw Error(ErrorCode::Unsupported, path,
              "image \"" + name + "\" gives a length in unknown unit \"" + unit + "\"");
}

std::optional<glm::vec3> lutColor(std::string lut) {
  for (char& c : lut)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (lut == "red")
    return glm::vec3(1, 0, 0);
  if (lut == "green")
    return glm::vec3(0, 1, 0);
  if (lut == "blue")
    return glm::vec3(0, 0, 1);
  if (lut == "gray" || lut == "grey")
    return glm::vec3(1, 1, 1);
  if (lut == "cyan")
    return glm::vec3(0, 1, 1);
  if (lut == "magenta")
    return glm::vec3(1, 0, 1);
  if (lut == "yellow")
    return glm::vec3(1, 1, 0);
  return std::nullopt;
}

// A non-negative integer attribute, at most `limit`.
std::uint64_t count(const fs::path& path, const std::string& image, const pugi::xml_node& node,
                    const char* attribute, std::uint64_t limit) {
  const pugi::xml_attribute a = node.attribute(attribute);
  const long long value = a.as_llong(-1);
  if (!a || value < 0 || static_cast<unsigned long long>(value) > limit) {
    throw Error(ErrorCode::Corrupt, path,
                "image \"" + image + "\": " + node.name() + " has no valid " + attribute + " (\"" +
                    a.as_string() + "\")");
  }
  return static_cast<std::uint64_t>(value);
}

// The parsed XML header, the file's version and the images it describes.
struct Header {
  int version = 2;
  std::uint64_t end = 0;  // offset of the first memory block
  std::vector<Layout> images;
};

// a × b + c without overflow, or nullopt.
std::optional<std::uint64_t> mulAdd(std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  std::uint64_t product = 0, sum = 0;
  if (__builtin_mul_overflow(a, b, &product) || __builtin_add_overflow(product, c, &sum))
    return std::nullopt;
  return sum;
}

// Channels (described channels × λ steps) and tiles an image may have; their lists are built
// before any voxel is read.
constexpr std::size_t kMaxChannels = 65536;
constexpr std::size_t kMaxTiles = 65536;

Layout describe(const fs::path& path, const std::string& name, const pugi::xml_node& element,
                const pugi::xml_node& imageDescription) {
  Layout layout;
  layout.name = name;
  const pugi::xml_node memory = element.child("Memory");
  layout.block = memory.attribute("MemoryBlockID").as_string();
  layout.blockSize = count(path, name, memory, "Size", UINT64_MAX / 2);

  std::vector<Dimension> dims;
  for (pugi::xml_node d : imageDescription.child("Dimensions").children("DimensionDescription")) {
    Dimension dim;
    dim.id = d.attribute("DimID").as_int(0);
    dim.count = count(path, name, d, "NumberOfElements", 1u << 30);
    dim.origin = d.attribute("Origin").as_double(0);
    dim.length = d.attribute("Length").as_double(0);
    dim.unit = d.attribute("Unit").as_string();
    dim.inc = count(path, name, d, "BytesInc", layout.blockSize);
    if (dim.count == 0) {
      throw Error(
          ErrorCode::Corrupt, path,
          "image \"" + name + "\": dimension " + std::to_string(dim.id) + " has 0 elements");
    }
    dims.push_back(dim);
  }
  struct Channel {
    std::uint64_t offset;
    int bits;
    int dataType;
    std::string lut;
  };
  std::vector<Channel> channels;
  for (pugi::xml_node c : imageDescription.child("Channels").children("ChannelDescription")) {
    channels.push_back({count(path, name, c, "BytesInc", layout.blockSize),
                        c.attribute("Resolution").as_int(0), c.attribute("DataType").as_int(0),
                        c.attribute("LUTName").as_string()});
  }
  if (channels.empty())
    throw Error(ErrorCode::Corrupt, path, "image \"" + name + "\" describes no channels");

  // Voxel type, from the channels' depth.
  const int bits = channels.front().bits;
  const int dataType = channels.front().dataType;
  for (const Channel& c : channels) {
    if (c.bits != bits || c.dataType != dataType) {
      layout.refusal = "its channels have different depths (" + std::to_string(bits) + " and " +
                       std::to_string(c.bits) + " bits)";
    }
  }
  if (dataType == 1 && bits == 32) {
    layout.type = VoxelType::Float32;
  } else if (dataType == 0 && bits >= 1 && bits <= 8) {
    layout.type = VoxelType::UInt8;
  } else if (dataType == 0 && bits > 8 && bits <= 16) {
    layout.type = VoxelType::UInt16;
  } else if (layout.refusal.empty()) {
    layout.refusal = "its voxels are of " + std::to_string(bits) + " bits" +
                     (dataType == 1 ? " (floating point)" : "") +
                     ", which this reader does not read";
  }
  layout.sampleBytes = bytesPerVoxel(layout.type);
  if (bits > 8 && bits < 16)
    layout.notes.push_back(std::to_string(bits) + "-bit data in 16-bit voxels");

  // The dimensions, by their role.
  const Dimension* x = nullptr;
  const Dimension* y = nullptr;
  const Dimension* z = nullptr;
  const Dimension* t = nullptr;
  const Dimension* tiles = nullptr;
  std::vector<const Dimension*> lambdas;
  for (const Dimension& d : dims) {
    const Dimension** slot = nullptr;
    switch (d.id) {
      case 1:
        slot = &x;
        break;
      case 2:
        slot = &y;
        break;
      case 3:
        slot = &z;
        break;
      case 4:
        slot = &t;
        break;
      case 10:
        slot = &tiles;
        break;
      case 5:
      case 9:
        lambdas.push_back(&d);
        continue;
      default:
        if (d.count > 1 && layout.refusal.empty()) {
          layout.refusal = "it has a dimension of id " + std::to_string(d.id) + " (" +
                           std::to_string(d.count) + " steps) that this reader does not read";
        }
        continue;
    }
    if (*slot) {
      throw Error(ErrorCode::Corrupt, path,
                  "image \"" + name + "\" lists dimension " + std::to_string(d.id) + " twice");
    }
    *slot = &d;
  }
  if (!x)
    throw Error(ErrorCode::Corrupt, path, "image \"" + name + "\" has no x dimension");

  auto step = [&](const Dimension* d) {
    if (!d || d->count < 2 || d->length == 0 || !std::isfinite(d->length))
      return 1.0;
    return std::abs(d->length) / static_cast<double>(d->count - 1) * toMicron(path, name, d->unit);
  };
  if (!y && z) {
    // An XZ scan: its z dimension is the image's y axis.
    y = z;
    z = nullptr;
    layout.notes.push_back("an XZ scan: its z axis is read as the image's y axis");
  }
  layout.extent = {x->count, y ? y->count : 1, z ? z->count : 1};
  layout.spacing = {step(x), y ? step(y) : 1.0, step(z)};
  layout.xInc = x->inc;
  layout.yInc = y ? y->inc : 0;
  layout.zInc = z ? z->inc : 0;
  layout.frames = t ? t->count : 1;
  layout.tInc = t ? t->inc : 0;
  if (z && z->count > 1 && z->length < 0) {
    layout.notes.push_back("z descends (step −" + number(step(z)) +
                           " µm): plane 0 is the top of the stack, read as stored");
  }

  // Channels: the described channels, then each λ axis, the described channels fastest.
  std::vector<std::string> names;
  std::vector<std::optional<glm::vec3>> colors;
  for (std::size_t i = 0; i < channels.size(); ++i) {
    std::string label = channels[i].lut;
    const bool unique =
        !label.empty() && std::count_if(channels.begin(), channels.end(),
                                        [&](const Channel& c) { return c.lut == label; }) == 1;
    names.push_back(unique ? label : "C" + std::to_string(i + 1));
    colors.push_back(lutColor(channels[i].lut));
    layout.channelOffset.push_back(channels[i].offset);
  }
  for (const Dimension* l : lambdas) {
    if (l->count < 2)
      continue;
    if (names.size() > kMaxChannels / l->count) {
      if (layout.refusal.empty())
        layout.refusal = "its λ axis of " + std::to_string(l->count) + " steps makes " +
                         std::to_string(names.size() * l->count) +
                         " channels; this reader reads at most " + std::to_string(kMaxChannels);
      break;
    }
    const bool emission = l->id == 5;
    const double nm = toMicron(path, name, l->unit) * 1e3;
    const double first = l->origin * nm;
    const double stepNm = l->length / static_cast<double>(l->count - 1) * nm;
    std::vector<std::string> nextNames;
    std::vector<std::optional<glm::vec3>> nextColors;
    std::vector<std::uint64_t> nextOffsets;
    for (std::size_t k = 0; k < l->count; ++k) {
      const std::string wave = std::string(emission ? "λ " : "λex ") +
                               number(first + static_cast<double>(k) * stepNm) + " nm";
      for (std::size_t i = 0; i < names.size(); ++i) {
        nextNames.push_back(names.size() == 1 && channels.size() == 1 ? wave
                                                                      : names[i] + " " + wave);
        nextColors.push_back(colors[i]);
        const std::optional<std::uint64_t> offset = mulAdd(k, l->inc, layout.channelOffset[i]);
        if (!offset && layout.refusal.empty()) {
          layout.refusalCode = ErrorCode::Inconsistent;
          layout.refusal = "its λ axis reaches past any memory block";
        }
        nextOffsets.push_back(offset.value_or(0));
      }
    }
    names = std::move(nextNames);
    colors = std::move(nextColors);
    layout.channelOffset = std::move(nextOffsets);
    layout.notes.push_back(std::string("the ") + (emission ? "emission" : "excitation") +
                           " λ axis (" + std::to_string(l->count) + " steps, " + number(first) +
                           "–" + number(first + static_cast<double>(l->count - 1) * stepNm) +
                           " nm) is read as channels");
  }
  for (std::size_t i = 0; i < names.size(); ++i)
    layout.channels.emplace_back(names[i], colors[i]);
  layout.tileCount = tiles ? tiles->count : 1;
  layout.tileInc = tiles ? tiles->inc : 0;
  return layout;
}

// Checks that every voxel of the series lies inside its memory block (as the XML sizes it).
void checkBounds(Layout& layout) {
  if (!layout.refusal.empty())
    return;
  std::uint64_t furthest = 0;
  for (std::uint64_t offset : layout.channelOffset)
    furthest = std::max(furthest, offset);
  std::optional<std::uint64_t> end = mulAdd(1, furthest, layout.base);
  const std::pair<std::size_t, std::uint64_t> axes[] = {{layout.extent.x, layout.xInc},
                                                        {layout.extent.y, layout.yInc},
                                                        {layout.extent.z, layout.zInc},
                                                        {layout.frames, layout.tInc}};
  for (const auto& [n, inc] : axes) {
    if (end)
      end = mulAdd(n - 1, inc, *end);
  }
  if (end)
    end = mulAdd(1, *end, layout.sampleBytes);
  if (!end || *end > layout.blockSize) {
    layout.refusalCode = ErrorCode::Inconsistent;
    layout.refusal = "its dimensions reach past the end of its memory block " + layout.block +
                     " (" + std::to_string(layout.blockSize) + " bytes)";
  }
}

// The images below `element` (its Children), depth first, named by their path below `prefix`.
void collect(const fs::path& path, const pugi::xml_node& element, const std::string& prefix,
             std::vector<Layout>& out, int depth) {
  if (depth > 64)
    throw Error(ErrorCode::Corrupt, path, "the XML header nests elements too deeply");
  for (pugi::xml_node child : element.child("Children").children("Element")) {
    const std::string own = child.attribute("Name").as_string();
    const std::string name = prefix.empty() ? own : prefix + "/" + own;
    const pugi::xml_node image = child.child("Data").child("Image");
    const pugi::xml_node description = image.child("ImageDescription");
    if (image && description && child.child("Memory").attribute("Size").as_ullong(0) > 0) {
      Layout layout = describe(path, name, child, description);
      if (layout.tileCount > kMaxTiles ||
          layout.tileCount * layout.channels.size() > kMaxTiles * 16) {
        if (layout.refusal.empty())
          layout.refusal = "its tile scan has " + std::to_string(layout.tileCount) + " tiles of " +
                           std::to_string(layout.channels.size()) +
                           " channels; this reader reads at most " + std::to_string(kMaxTiles) +
                           " tiles, and " + std::to_string(kMaxTiles * 16) + " tile channels";
        out.push_back(std::move(layout));
      } else if (layout.tileCount <= 1) {
        checkBounds(layout);
        out.push_back(std::move(layout));
      } else {
        std::vector<pugi::xml_node> fields;
        for (pugi::xml_node a : image.children("Attachment")) {
          if (std::string_view(a.attribute("Name").as_string()) == "TileScanInfo") {
            for (pugi::xml_node tile : a.children("Tile"))
              fields.push_back(tile);
          }
        }
        for (std::size_t k = 0; k < layout.tileCount; ++k) {
          Layout tile = layout;
          tile.name = name + " tile " + std::to_string(k + 1);
          const std::optional<std::uint64_t> base = mulAdd(k, layout.tileInc, 0);
          tile.base = base.value_or(0);
          if (!base && tile.refusal.empty()) {
            tile.refusalCode = ErrorCode::Inconsistent;
            tile.refusal = "its tile reaches past any memory block";
          }
          std::string note = "tile " + std::to_string(k + 1) + " of " +
                             std::to_string(layout.tileCount) + " of the tile scan";
          if (fields.size() == layout.tileCount) {
            note += " (field x " + std::string(fields[k].attribute("FieldX").as_string()) + ", y " +
                    fields[k].attribute("FieldY").as_string() + ")";
          }
          tile.notes.insert(tile.notes.begin(),
                            note + ": tiles are read as series of their own, not stitched");
          checkBounds(tile);
          out.push_back(std::move(tile));
        }
      }
    }
    collect(path, child, name, out, depth + 1);
  }
}

// Reads the XML header of `file`.
Header readHeader(const BinaryFile& file) {
  const fs::path& path = file.path();
  const std::vector<std::byte> start = file.bytes(0, 13, "the LIF header");
  ByteReader r(start, path, "the LIF header");
  const std::int32_t magic = r.i32();
  r.skip(4);
  const std::uint8_t mark = r.u8();
  const std::int32_t characters = r.i32();
  if (magic != kMagic || mark != kMark)
    throw Error(ErrorCode::Corrupt, path, "does not start with the LIF header marks");
  if (characters <= 0)
    throw Error(ErrorCode::Corrupt, path, "its XML header is empty");
  const std::uint64_t bytes = 2 * static_cast<std::uint64_t>(characters);
  checkedByteCount(path, {static_cast<std::size_t>(bytes), 2}, ReadOptions{});  // UTF-16 and UTF-8
  const std::vector<std::byte> text = file.bytes(13, bytes, "the XML header");
  const std::string xml = utf16ToUtf8(text);

  pugi::xml_document doc;
  const pugi::xml_parse_result parsed = doc.load_buffer(xml.data(), xml.size());
  if (!parsed) {
    throw Error(ErrorCode::Corrupt, path,
                std::string("its XML header is damaged: ") + parsed.description() +
                    " at character " + std::to_string(parsed.offset));
  }
  const pugi::xml_node root = doc.child("LMSDataContainerHeader");
  if (!root)
    throw Error(ErrorCode::Corrupt, path, "its XML header has no LMSDataContainerHeader");
  Header header;
  header.version = root.attribute("Version").as_int(0);
  if (header.version != 1 && header.version != 2) {
    throw Error(ErrorCode::Unsupported, path,
                "is a LIF of version \"" + std::string(root.attribute("Version").as_string()) +
                    "\"; this reader reads versions 1 and 2");
  }
  header.end = 13 + bytes;
  // The root element is the project; its children are the images and folders.
  for (pugi::xml_node element : root.children("Element"))
    collect(path, element, "", header.images, 0);
  return header;
}

struct Block {
  std::uint64_t offset = 0;  // of the data
  std::uint64_t size = 0;
};

// The memory blocks, by id, walking them from the end of the header, and whether the file
// ends before the last block does. The walk stops at a block whose header or data runs past
// the end of the file (reading such data then says the file is truncated).
struct Blocks {
  std::map<std::string, Block> byId;
  bool cut = false;
};

Blocks walkBlocks(const BinaryFile& file, const Header& header) {
  Blocks blocks;
  const std::size_t sizeBytes = header.version == 1 ? 4 : 8;
  const std::size_t fixed = 4 + 4 + 1 + sizeBytes + 1 + 4;
  std::uint64_t at = header.end;
  while (at < file.size()) {
    if (file.size() - at < fixed) {
      blocks.cut = true;
      break;
    }
    const std::string where = "the memory block header at offset " + std::to_string(at);
    const std::vector<std::byte> head = file.bytes(at, fixed, where);
    ByteReader r(head, file.path(), where);
    const std::int32_t magic = r.i32();
    r.skip(4);
    const std::uint8_t mark = r.u8();
    const std::uint64_t size = sizeBytes == 4 ? r.u32() : r.u64();
    const std::uint8_t mark2 = r.u8();
    const std::int32_t characters = r.i32();
    if (magic != kMagic || mark != kMark || mark2 != kMark || characters < 0 || characters > 4096) {
      throw Error(ErrorCode::Corrupt, file.path(),
                  "the memory block at offset " + std::to_string(at) + " is damaged");
    }
    const std::uint64_t idAt = at + fixed;
    const std::uint64_t idBytes = 2 * static_cast<std::uint64_t>(characters);
    if (file.size() - idAt < idBytes) {
      blocks.cut = true;
      break;
    }
    const std::vector<std::byte> id = file.bytes(idAt, idBytes, "the id of " + where);
    const std::uint64_t data = idAt + idBytes;
    blocks.byId[utf16ToUtf8(id)] = {data, size};
    if (size > file.size() - data) {
      blocks.cut = true;
      break;
    }
    at = data + size;
  }
  return blocks;
}

// What read() and the streamed source share: the file, a series' layout and its block.
struct Source {
  BinaryFile file;
  Layout layout;
  Block block;
};

Source open(const fs::path& path, const ReadOptions& options) {
  BinaryFile file(path);
  Header header = readHeader(file);
  std::vector<std::string> names;
  for (const Layout& l : header.images)
    names.push_back(l.name);
  if (names.empty())
    throw Error(ErrorCode::Unsupported, path, "holds no image with voxels");
  Layout layout = std::move(header.images[chooseSeries(path, options, names)]);
  if (!layout.refusal.empty())
    throw Error(layout.refusalCode, path,
                "image \"" + layout.name + "\" cannot be read: " + layout.refusal);
  const Blocks blocks = walkBlocks(file, header);
  const auto found = blocks.byId.find(layout.block);
  if (found == blocks.byId.end() && blocks.cut) {
    throw Error(ErrorCode::Truncated, path,
                "the memory block " + layout.block + " of image \"" + layout.name +
                    "\" is missing: the file ends (at " + std::to_string(file.size()) +
                    " bytes) before it");
  }
  if (found == blocks.byId.end()) {
    throw Error(ErrorCode::Inconsistent, path,
                "the memory block " + layout.block + " of image \"" + layout.name +
                    "\" is not in the file");
  }
  if (found->second.size < layout.blockSize) {
    throw Error(ErrorCode::Inconsistent, path,
                "the memory block " + layout.block + " of image \"" + layout.name + "\" holds " +
                    std::to_string(found->second.size) + " bytes but the XML says " +
                    std::to_string(layout.blockSize));
  }
  return {std::move(file), std::move(layout), found->second};
}

// Reads time point `t` of the series: one volume per channel. `progress` is called per plane
// with the planes done so far.
template <typename Progress>
std::vector<Volume> readTimePoint(const Source& source, std::size_t t, const ReadOptions& options,
                                  Progress&& progress) {
  const Layout& l = source.layout;
  const std::uint64_t span = l.planeSpan();
  checkedByteCount(source.file.path(), {static_cast<std::size_t>(span)}, options);
  std::vector<std::byte> plane(static_cast<std::size_t>(span));
  const std::size_t planeBytes = l.extent.x * l.extent.y * l.sampleBytes;
  const bool packed = l.xInc == l.sampleBytes && l.yInc == l.extent.x * l.sampleBytes;
  std::vector<Volume> volumes;
  for (std::size_t c = 0; c < l.channels.size(); ++c) {
    Volume v = Volume::allocate(l.type, l.extent);
    for (std::size_t z = 0; z < l.extent.z; ++z) {
      const std::uint64_t at =
          source.block.offset + l.base + l.channelOffset[c] + z * l.zInc + t * l.tInc;
      std::byte* out = v.bytes().data() + z * planeBytes;
      const std::string what = "the voxels of image \"" + l.name + "\" (channel " +
                               std::to_string(c + 1) + ", plane " + std::to_string(z + 1) +
                               ", time point " + std::to_string(t + 1) + ")";
      if (packed) {
        source.file.read(at, {out, planeBytes}, what);
      } else {
        source.file.read(at, plane, what);
        for (std::size_t y = 0; y < l.extent.y; ++y) {
          for (std::size_t x = 0; x < l.extent.x; ++x) {
            std::memcpy(out + (y * l.extent.x + x) * l.sampleBytes,
                        plane.data() + y * l.yInc + x * l.xInc, l.sampleBytes);
          }
        }
      }
      progress();
    }
    v.setSpacing(l.spacing);
    v.setUnit("µm");
    volumes.push_back(std::move(v));
  }
  return volumes;
}

class LifFrames final : public FrameSource {
 public:
  explicit LifFrames(Source source) : source_(std::move(source)) {}
  std::vector<Volume> readFrame(std::size_t frame) const override {
    ReadOptions unlimited;
    unlimited.memoryLimit = SIZE_MAX;
    return readTimePoint(source_, frame, unlimited, [] {});
  }

 private:
  Source source_;
};

class LifReader final : public Reader {
 public:
  std::string_view name() const override { return "lif"; }

  // int32 0x70, the header's length, 0x2A, and a count of UTF-16 characters that the length
  // agrees with.
  bool probe(const ProbeInput& input) const override {
    if (input.isDirectory || input.head.size() < 13)
      return false;
    std::int32_t magic = 0, length = 0, characters = 0;
    std::memcpy(&magic, input.head.data(), 4);
    std::memcpy(&length, input.head.data() + 4, 4);
    std::memcpy(&characters, input.head.data() + 9, 4);
    return magic == kMagic && input.head[8] == std::byte{kMark} && characters > 0 &&
           static_cast<std::int64_t>(length) == 5 + 2 * static_cast<std::int64_t>(characters);
  }

  std::vector<SeriesInfo> listSeries(const fs::path& path, const ReadOptions&) const override {
    BinaryFile file(path);
    const Header header = readHeader(file);
    std::vector<SeriesInfo> list;
    for (const Layout& l : header.images) {
      SeriesInfo info;
      info.name = l.name;
      info.extent = l.extent;
      info.frames = l.frames;
      info.type = l.type;
      info.spacing = l.spacing;
      info.unit = "µm";
      info.channels = l.channels;
      info.levels = {l.extent};
      info.notes = l.notes;
      if (!l.refusal.empty())
        info.notes.push_back("cannot be read: " + l.refusal);
      list.push_back(std::move(info));
    }
    return list;
  }

  std::optional<Dataset> openStreamed(const fs::path& path, const ReadOptions& options,
                                      std::size_t budget) const override {
    Source source = open(path, options);
    const Layout& l = source.layout;
    if (l.frames <= 1)
      return std::nullopt;
    // Two time points are kept, and one more is read.
    checkedByteCount(
        path, {l.extent.x, l.extent.y, l.extent.z, l.channels.size(), 3, l.sampleBytes}, options);
    const FrameShape shape{l.type, l.extent, l.spacing, "µm", l.channels.size()};
    std::vector<ChannelInfo> channels = l.channels;
    const std::size_t frames = l.frames;
    const std::string series = l.name;
    auto frameSource = std::make_shared<LifFrames>(std::move(source));
    Dataset dataset = Dataset::streamed(std::move(channels), frames, shape, frameSource, budget);
    dataset.setSource(path.string());
    dataset.setReader("lif");
    dataset.setSeries(series);
    return dataset;
  }

  Dataset read(const fs::path& path, const ReadOptions& options) const override {
    const Source source = open(path, options);
    const Layout& l = source.layout;
    checkedByteCount(
        path, {l.extent.x, l.extent.y, l.extent.z, l.channels.size(), l.frames, l.sampleBytes},
        options);
    Dataset dataset(l.channels, l.frames);
    const double planes = static_cast<double>(l.extent.z * l.channels.size() * l.frames);
    std::size_t done = 0;
    for (std::size_t t = 0; t < l.frames; ++t) {
      std::vector<Volume> volumes = readTimePoint(source, t, options, [&] {
        ++done;
        if (options.progress && !options.progress(static_cast<double>(done) / planes))
          throw Error(ErrorCode::Cancelled, path, "reading was stopped");
      });
      for (std::size_t c = 0; c < volumes.size(); ++c)
        dataset.setVolume(c, t, std::move(volumes[c]));
    }
    dataset.setSource(path.string());
    dataset.setReader("lif");
    dataset.setSeries(l.name);
    return dataset;
  }
};

}  // namespace

std::unique_ptr<Reader> makeLifReader() {
  return std::make_unique<LifReader>();
}

}  // namespace fluxel

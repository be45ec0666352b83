// ImageJ hyperstacks: "key=value" lines in the first page's description give
// the channel/slice/frame counts and the z spacing and unit; XResolution gives
// the xy spacing; the private IJMetadata tag holds the channel LUTs.
#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>

#include "io/MemoryBudget.h"
#include "io/tiff/Dialects.h"

namespace fluxel::tiff {

namespace {

std::map<std::string, std::string> parseDescription(const std::string& text) {
  std::map<std::string, std::string> values;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos)
      end = text.size();
    const std::string line = text.substr(start, end - start);
    const std::size_t eq = line.find('=');
    if (eq != std::string::npos) {
      std::string value = line.substr(eq + 1);
      while (!value.empty() && (value.back() == '\r' || value.back() == ' '))
        value.pop_back();
      values[line.substr(0, eq)] = value;
    }
    start = end + 1;
  }
  return values;
}

std::size_t countValue(const TiffFile& file, const std::map<std::string, std::string>& values,
                       const char* key) {
  const auto it = values.find(key);
  if (it == values.end())
    return 1;
  std::size_t n = 0;
  const auto [ptr, ec] =
      std::from_chars(it->second.data(), it->second.data() + it->second.size(), n);
  if (ec != std::errc() || n == 0) {
    file.fail(ErrorCode::Inconsistent,
              std::string("ImageJ metadata has an invalid ") + key + " value '" + it->second + "'");
  }
  return n;
}

std::uint32_t readU32(const std::uint8_t* p, bool bigEndian) {
  return bigEndian ? (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) |
                         (std::uint32_t{p[2]} << 8) | p[3]
                   : (std::uint32_t{p[3]} << 24) | (std::uint32_t{p[2]} << 16) |
                         (std::uint32_t{p[1]} << 8) | p[0];
}

// Channel colours from the LUT entries of the IJMetadata tag: the colour of a
// channel is the brightest entry of its LUT. Malformed blocks are ignored:
// colours are a nicety, never a reason to refuse a file.
void readLutColours(TiffFile& file, std::vector<ChannelInfo>& channels) {
  TIFF* tif = file.get();
  const std::vector<std::uint8_t> countBytes = readByteTag(tif, kTagIJMetadataByteCounts);
  const std::vector<std::uint8_t> data = readByteTag(tif, kTagIJMetadata);
  if (countBytes.size() < 8 || countBytes.size() % 4 != 0 || data.size() < 4)
    return;
  std::vector<std::uint32_t> counts(countBytes.size() / 4);
  std::memcpy(counts.data(), countBytes.data(), countBytes.size());  // host order from libtiff
  const bool bigEndian = data[0] == 'I' && data[1] == 'J';
  if (!bigEndian && !(data[0] == 'J' && data[1] == 'I'))
    return;
  const std::size_t headerSize = counts[0];
  if (headerSize > data.size() || headerSize < 4 || (headerSize - 4) % 8 != 0)
    return;

  std::size_t block = 1;            // index into counts of the next data block
  std::size_t offset = headerSize;  // byte offset of the next data block
  std::size_t channel = 0;
  for (std::size_t h = 4; h + 8 <= headerSize; h += 8) {
    const std::uint32_t type = readU32(&data[h], bigEndian);
    const std::uint32_t n = readU32(&data[h + 4], bigEndian);
    for (std::uint32_t k = 0; k < n && block < counts.size(); ++k, ++block) {
      const std::size_t size = counts[block];
      if (offset + size > data.size())
        return;
      constexpr std::uint32_t kLuts = 0x6c757473;  // "luts"
      if (type == kLuts && size == 768 && channel < channels.size()) {
        const std::uint8_t* lut = &data[offset];
        channels[channel++].color =
            glm::vec3(lut[255] / 255.0f, lut[511] / 255.0f, lut[767] / 255.0f);
      }
      offset += size;
    }
  }
}

}  // namespace

bool isImageJ(const PageInfo& first) {
  return first.description.rfind("ImageJ=", 0) == 0;
}

TiffLayout imageJLayout(TiffFile& file, const PageInfo& first) {
  const auto values = parseDescription(first.description);
  TiffLayout layout;
  layout.flavour = "tiff/imagej";
  layout.type = pageVoxelType(file, first);
  layout.channels = countValue(file, values, "channels");
  layout.frames = countValue(file, values, "frames");
  const std::size_t slices = countValue(file, values, "slices");
  const std::size_t images = values.count("images") ? countValue(file, values, "images")
                                                    : layout.channels * slices * layout.frames;
  std::size_t z = slices;
  // A plain ImageJ stack (not a hyperstack) gives only images=N: they are z.
  if (!values.count("slices") && !values.count("frames") && layout.channels == 1)
    z = images;
  if (layout.channels * z * layout.frames != images) {
    file.fail(ErrorCode::Inconsistent, "ImageJ metadata declares " + std::to_string(images) +
                                           " images but " + std::to_string(layout.channels) +
                                           " channels × " + std::to_string(z) + " slices × " +
                                           std::to_string(layout.frames) + " frames");
  }
  if (first.samplesPerPixel != 1) {
    file.fail(ErrorCode::Unsupported, "ImageJ RGB stacks are not supported");
  }
  layout.extent = {first.width, first.height, z};

  if (auto res =
          spacingFromResolution(first.xResolution, first.yResolution, first.resolutionUnit)) {
    layout.spacing.x = res->x;
    layout.spacing.y = res->y;
  }
  if (auto it = values.find("spacing"); it != values.end()) {
    const double dz = std::strtod(it->second.c_str(), nullptr);
    if (dz > 0)
      layout.spacing.z = dz;
  }
  if (auto it = values.find("unit"); it != values.end())
    layout.unit = normalizeUnit(it->second);
  layout.channelInfo.resize(layout.channels);
  readLutColours(file, layout.channelInfo);

  // Hyperstack pages are ordered channel fastest, then slice, then frame.
  const tdir_t pages = file.directoryCount();
  if (pages >= images) {
    for (std::size_t i = 0; i < images; ++i) {
      layout.planes.push_back({static_cast<tdir_t>(i), 0, i % layout.channels,
                               (i / layout.channels) % z, i / (layout.channels * z)});
    }
  } else if (pages == 1 && first.compression == COMPRESSION_NONE && !first.tiled) {
    // Large ImageJ stacks: one page, then every further plane stored raw.
    uint64_t* offsets = nullptr;
    if (TIFFGetField(file.get(), TIFFTAG_STRIPOFFSETS, &offsets) != 1 || !offsets) {
      file.fail(ErrorCode::Corrupt, "first page has no strip offsets");
    }
    layout.contiguousOffset = offsets[0];
    checkedByteCount(file.path(), {first.width, first.height, images, bytesPerVoxel(layout.type)},
                     ReadOptions{});
    // The planes that lie wholly in the file; those after them are missing.
    const std::uint64_t size = std::filesystem::file_size(file.path());
    const std::size_t planeBytes = first.planeBytes(layout.type);
    const std::size_t present =
        offsets[0] >= size ? 0 : std::min<std::size_t>(images, (size - offsets[0]) / planeBytes);
    for (std::size_t i = 0; i < present; ++i) {
      layout.planes.push_back(
          {0, 0, i % layout.channels, (i / layout.channels) % z, i / (layout.channels * z)});
    }
    if (present < images) {
      layout.missing = "ImageJ metadata declares " + std::to_string(images) +
                       " images stored one after another from offset " +
                       std::to_string(offsets[0]) + ", but the file (" + std::to_string(size) +
                       " bytes) ends after " + std::to_string(present) +
                       " of them: " + std::to_string(images - present) + " images are missing";
    }
  } else {
    for (std::size_t i = 0; i < pages; ++i) {
      layout.planes.push_back({static_cast<tdir_t>(i), 0, i % layout.channels,
                               (i / layout.channels) % z, i / (layout.channels * z)});
    }
    layout.missing = "ImageJ metadata declares " + std::to_string(images) +
                     " images but the file has " + std::to_string(pages) +
                     " pages: " + std::to_string(images - pages) + " images are missing";
  }
  return layout;
}

}  // namespace fluxel::tiff

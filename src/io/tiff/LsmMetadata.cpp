// Zeiss LSM: a TIFF whose first page carries the CZ_LSMINFO structure
// (dimensions and voxel sizes in metres). Every image page holds all channels
// as samples; each image page is followed by a thumbnail page that we skip.
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "io/tiff/Dialects.h"

namespace fluxel::tiff {

namespace {

// Offsets into CZ_LSMINFO (little-endian, as all LSM files are).
constexpr std::size_t kDimensionX = 8, kDimensionY = 12, kDimensionZ = 16;
constexpr std::size_t kDimensionChannels = 20, kDimensionTime = 24;
constexpr std::size_t kVoxelSizeX = 40, kVoxelSizeY = 48, kVoxelSizeZ = 56;
constexpr std::size_t kOffsetChannelColors = 108;
constexpr std::size_t kMinimumSize = 112;

template <typename T>
T readLe(const std::vector<std::uint8_t>& bytes, std::size_t offset) {
  T value{};
  std::memcpy(&value, bytes.data() + offset, sizeof(T));
  return value;  // LSM is little-endian and so are the hosts we build for
}

// Channel colours and names live in a block elsewhere in the file. Anything
// odd there is ignored: it only decorates the data.
void readChannelColours(const TiffFile& file, std::uint32_t offset,
                        std::vector<ChannelInfo>& channels) {
  if (offset == 0)
    return;
  std::ifstream in(file.path(), std::ios::binary);
  in.seekg(offset);
  std::int32_t header[6] = {};  // block size, colours, names, colours offset, names offset, mono
  if (!in.read(reinterpret_cast<char*>(header), sizeof header))
    return;
  const std::int32_t blockSize = header[0];
  if (blockSize < 24 || blockSize > (1 << 20))
    return;
  std::vector<std::uint8_t> block(static_cast<std::size_t>(blockSize));
  in.seekg(offset);
  if (!in.read(reinterpret_cast<char*>(block.data()), blockSize))
    return;
  const auto colours = static_cast<std::size_t>(std::max(0, header[1]));
  const auto coloursAt = static_cast<std::size_t>(std::max(0, header[3]));
  for (std::size_t c = 0; c < colours && c < channels.size(); ++c) {
    const std::size_t at = coloursAt + 4 * c;
    if (at + 4 > block.size())
      break;
    channels[c].color =
        glm::vec3(block[at] / 255.0f, block[at + 1] / 255.0f, block[at + 2] / 255.0f);
  }
  std::size_t at = static_cast<std::size_t>(std::max(0, header[4]));
  for (std::size_t c = 0; c < channels.size() && at < block.size();) {
    std::string name;
    while (at < block.size() && block[at] != 0)
      name += static_cast<char>(block[at++]);
    while (at < block.size() && block[at] == 0)
      ++at;
    if (!name.empty())
      channels[c++].name = name;
  }
}

}  // namespace

bool isLsm(TiffFile& file) {
  return TIFFFieldWithTag(file.get(), kTagLsmInfo) != nullptr &&
         !readByteTag(file.get(), kTagLsmInfo).empty();
}

TiffLayout lsmLayout(TiffFile& file, const PageInfo& first) {
  const std::vector<std::uint8_t> info = readByteTag(file.get(), kTagLsmInfo);
  if (info.size() < kMinimumSize)
    file.fail(ErrorCode::Corrupt, "the LSM info block is too short");
  const auto dim = [&](std::size_t offset, const char* what) {
    const std::int32_t v = readLe<std::int32_t>(info, offset);
    if (v <= 0 || v > (1 << 24)) {
      file.fail(ErrorCode::Inconsistent,
                std::string("LSM ") + what + " is invalid (" + std::to_string(v) + ")");
    }
    return static_cast<std::size_t>(v);
  };
  TiffLayout layout;
  layout.flavour = "lsm";
  layout.type = pageVoxelType(file, first);
  layout.extent = {dim(kDimensionX, "width"), dim(kDimensionY, "height"),
                   dim(kDimensionZ, "depth")};
  layout.channels = dim(kDimensionChannels, "channel count");
  layout.frames = dim(kDimensionTime, "time point count");
  if (layout.extent.x != first.width || layout.extent.y != first.height) {
    file.fail(ErrorCode::Inconsistent, "LSM dimensions differ from the first page");
  }
  if (first.samplesPerPixel != layout.channels) {
    file.fail(ErrorCode::Inconsistent, "LSM declares " + std::to_string(layout.channels) +
                                           " channels but pages hold " +
                                           std::to_string(first.samplesPerPixel) + " samples");
  }
  const double metresToMicron = 1e6;
  const double sizes[3] = {readLe<double>(info, kVoxelSizeX), readLe<double>(info, kVoxelSizeY),
                           readLe<double>(info, kVoxelSizeZ)};
  for (int a = 0; a < 3; ++a) {
    if (sizes[a] > 0)
      layout.spacing[a] = sizes[a] * metresToMicron;
  }
  layout.unit = "µm";
  layout.channelInfo.resize(layout.channels);
  readChannelColours(file, readLe<std::uint32_t>(info, kOffsetChannelColors), layout.channelInfo);

  // Image pages (new-subfile-type 0) in z-then-time order; thumbnails skipped.
  const tdir_t pages = file.directoryCount();
  std::size_t image = 0;
  const std::size_t images = layout.extent.z * layout.frames;
  for (tdir_t p = 0; p < pages && image < images; ++p) {
    file.setDirectory(p);
    std::uint32_t subfile = 0;
    TIFFGetFieldDefaulted(file.get(), TIFFTAG_SUBFILETYPE, &subfile);
    if (subfile & FILETYPE_REDUCEDIMAGE)
      continue;
    for (std::size_t c = 0; c < layout.channels; ++c) {
      layout.planes.push_back(
          {p, static_cast<std::uint16_t>(c), c, image % layout.extent.z, image / layout.extent.z});
    }
    ++image;
  }
  if (image < images) {
    file.fail(ErrorCode::Truncated, "LSM declares " + std::to_string(images) +
                                        " images but the file holds " + std::to_string(image));
  }
  file.setDirectory(0);
  return layout;
}

}  // namespace fluxel::tiff

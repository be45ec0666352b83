#include "io/zarr/ZarrWriter.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstring>

#include <nlohmann/json.hpp>

#include "core/Error.h"
#include "core/Parallel.h"
#include "io/AtomicFile.h"
#include "io/Codecs.h"

namespace fluxel::zarr {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string dtypeOf(VoxelType type) {
  switch (type) {
    case VoxelType::UInt8:
      return "|u1";
    case VoxelType::UInt16:
      return "<u2";
    case VoxelType::Float32:
      return "<f4";
  }
  return "|u1";
}

json compressorOf(const WriteCodec& codec) {
  switch (codec.compression) {
    case Compression::None:
      return nullptr;
    case Compression::Zstd:
      return {{"id", "zstd"}, {"level", codec.level}};
    case Compression::Blosc:
      return {{"id", "blosc"},
              {"cname", "zstd"},
              {"clevel", codec.level},
              {"shuffle", 1},
              {"blocksize", 0}};
  }
  return nullptr;
}

std::string hexColour(const glm::vec3& c) {
  char text[8];
  auto byte = [](float v) {
    return static_cast<unsigned>(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f);
  };
  std::snprintf(text, sizeof text, "%02X%02X%02X", byte(c.r), byte(c.g), byte(c.b));
  return text;
}

}  // namespace

ArrayWriter::ArrayWriter(fs::path folder, std::vector<std::uint64_t> shape,
                         std::vector<std::uint64_t> chunks, VoxelType type, WriteCodec codec)
    : folder_(std::move(folder)),
      shape_(std::move(shape)),
      chunks_(std::move(chunks)),
      type_(type),
      codec_(codec) {
  if (shape_.size() < 3 || shape_.size() != chunks_.size() ||
      std::find(chunks_.begin(), chunks_.end(), 0u) != chunks_.end())
    throw Error(ErrorCode::InvalidArgument, folder_,
                "an array needs z, y, x and a chunk size for each");
  std::error_code ec;
  fs::create_directories(folder_, ec);
  if (ec)
    throw Error(ErrorCode::WriteFailed, folder_, "cannot make the folder: " + ec.message());
  const json meta = {{"zarr_format", 2},
                     {"shape", shape_},
                     {"chunks", chunks_},
                     {"dtype", dtypeOf(type_)},
                     {"compressor", compressorOf(codec_)},
                     {"fill_value", 0},
                     {"order", "C"},
                     {"filters", nullptr},
                     {"dimension_separator", "/"}};
  writeTextFileAtomically(folder_ / ".zarray", meta.dump(2, ' ', true) + "\n");
}

std::uint64_t ArrayWriter::writeChunk(const std::vector<std::uint64_t>& index,
                                      const std::vector<std::byte>& data) const {
  fs::path file = folder_;
  for (std::size_t d = 0; d + 1 < index.size(); ++d)
    file /= std::to_string(index[d]);
  std::error_code ec;
  fs::create_directories(file, ec);
  if (ec)
    throw Error(ErrorCode::WriteFailed, file, "cannot make the folder: " + ec.message());
  file /= std::to_string(index.back());
  std::vector<std::byte> packed;
  const std::vector<std::byte>* stored = &data;
  if (codec_.compression == Compression::Zstd) {
    packed = compress(Codec::Zstd, data, codec_.level);
    stored = &packed;
  } else if (codec_.compression == Compression::Blosc) {
    packed = compress(Codec::Blosc, data, codec_.level, bytesPerVoxel(type_));
    stored = &packed;
  }
  std::FILE* f = std::fopen(file.c_str(), "wb");
  if (!f)
    throw Error(ErrorCode::WriteFailed, file, "cannot create the chunk file");
  const std::size_t written = std::fwrite(stored->data(), 1, stored->size(), f);
  const bool closed = std::fclose(f) == 0;
  if (written != stored->size() || !closed)
    throw Error(ErrorCode::WriteFailed, file, "the chunk could not be written (is the disk full?)");
  return stored->size();
}

std::uint64_t ArrayWriter::writeSlab(const std::vector<std::uint64_t>& leading, std::uint64_t z0,
                                     const std::byte* voxels, std::uint64_t planes,
                                     unsigned threads) const {
  const std::size_t nd = shape_.size();
  const std::uint64_t nz = shape_[nd - 3], ny = shape_[nd - 2], nx = shape_[nd - 1];
  const std::uint64_t cz = chunks_[nd - 3], cy = chunks_[nd - 2], cx = chunks_[nd - 1];
  if (leading.size() != nd - 3 || z0 % cz != 0 || z0 + planes > nz ||
      (planes % cz != 0 && z0 + planes != nz))
    throw Error(ErrorCode::InvalidArgument, folder_,
                "a slab of planes " + std::to_string(z0) + " to " + std::to_string(z0 + planes) +
                    " does not fit the array's chunks");
  const std::uint64_t zChunks = (planes + cz - 1) / cz, yChunks = (ny + cy - 1) / cy,
                      xChunks = (nx + cx - 1) / cx;
  const std::size_t b = bytesPerVoxel(type_);
  const std::byte* src = voxels;
  std::atomic<std::uint64_t> bytes{0};
  parallelFor(
      0, static_cast<std::size_t>(zChunks * yChunks * xChunks), threads, [&](std::size_t job) {
        const std::uint64_t xc = job % xChunks, yc = (job / xChunks) % yChunks,
                            zc = job / (xChunks * yChunks);
        std::vector<std::byte> chunk(static_cast<std::size_t>(cz * cy * cx) * b, std::byte{0});
        const std::uint64_t zEnd = std::min<std::uint64_t>(planes, (zc + 1) * cz);
        const std::uint64_t yEnd = std::min(ny, (yc + 1) * cy), xEnd = std::min(nx, (xc + 1) * cx);
        const std::size_t rowBytes = static_cast<std::size_t>(xEnd - xc * cx) * b;
        bool any = false;
        for (std::uint64_t z = zc * cz; z < zEnd; ++z) {
          for (std::uint64_t y = yc * cy; y < yEnd; ++y) {
            const std::byte* row = src + ((z * ny + y) * nx + xc * cx) * b;
            std::byte* dst = chunk.data() + (((z - zc * cz) * cy + (y - yc * cy)) * cx) * b;
            std::memcpy(dst, row, rowBytes);
            if (!any)
              any = std::any_of(row, row + rowBytes, [](std::byte v) { return v != std::byte{0}; });
          }
        }
        if (!any)
          return;  // reads as the fill value
        std::vector<std::uint64_t> index = leading;
        index.insert(index.end(), {z0 / cz + zc, yc, xc});
        bytes += writeChunk(index, chunk);
      });
  return bytes.load();
}

std::optional<std::string> ngffUnit(const std::string& unit) {
  if (unit == "µm" || unit == "um" || unit == "micron")
    return "micrometer";
  if (unit == "nm")
    return "nanometer";
  if (unit == "mm")
    return "millimeter";
  if (unit == "cm")
    return "centimeter";
  if (unit == "m")
    return "meter";
  if (unit == "Å")
    return "angstrom";
  return std::nullopt;
}

void writeNgffGroup(const fs::path& root, const NgffImage& image) {
  json axes = json::array();
  if (image.timeAxis)
    axes.push_back({{"name", "t"}, {"type", "time"}});
  axes.push_back({{"name", "c"}, {"type", "channel"}});
  const std::optional<std::string> unit = ngffUnit(image.unit);
  for (const char* name : {"z", "y", "x"}) {
    json axis = {{"name", name}, {"type", "space"}};
    if (unit)
      axis["unit"] = *unit;
    axes.push_back(axis);
  }
  json datasets = json::array();
  for (std::size_t l = 0; l < image.paths.size(); ++l) {
    const glm::dvec3& s = image.spacing.at(l);
    json scale = json::array();
    if (image.timeAxis)
      scale.push_back(1.0);
    scale.insert(scale.end(), {1.0, s.z, s.y, s.x});
    datasets.push_back(
        {{"path", image.paths[l]},
         {"coordinateTransformations", json::array({{{"type", "scale"}, {"scale", scale}}})}});
  }
  json multiscale = {
      {"version", "0.4"},
      {"axes", axes},
      {"datasets", datasets},
      {"type", image.downsampling},
      {"metadata",
       {{"method", image.downsampling == "mode" ? "the most frequent of each 2x2(x2) block"
                                                : "the mean of each 2x2(x2) block"}}}};
  if (!image.name.empty())
    multiscale["name"] = image.name;
  json channels = json::array();
  for (const NgffChannel& c : image.channels) {
    channels.push_back(
        {{"label", c.label},
         {"color", hexColour(c.color)},
         {"active", true},
         {"window",
          {{"start", c.window.x}, {"end", c.window.y}, {"min", c.limits.x}, {"max", c.limits.y}}}});
  }
  const json attrs = {{"multiscales", json::array({multiscale})},
                      {"omero", {{"version", "0.4"}, {"channels", channels}}}};
  writeTextFileAtomically(root / ".zgroup", json({{"zarr_format", 2}}).dump() + "\n");
  writeTextFileAtomically(root / ".zattrs", attrs.dump(2, ' ', true) + "\n");
}

}  // namespace fluxel::zarr

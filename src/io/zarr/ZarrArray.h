#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/VoxelType.h"

namespace fluxel::zarr {

// The numbers a Zarr array may hold (v2 dtype "<u2", v3 data_type "uint16").
enum class Element { UInt8, Int8, UInt16, Int16, UInt32, Int32, UInt64, Int64, Float32, Float64 };

// A metadata file (.zarray, .zattrs, zarr.json) parsed; Error naming the
// file when it cannot be read or is not JSON.
nlohmann::json readJson(const std::filesystem::path& file);

// The voxel type an element is read as: uint8, uint16 and float32 as they
// are; every other type as float32 (exact for integers below 2^24).
VoxelType voxelTypeFor(Element element);
// True when an element is read as it is stored (voxelTypeFor(element) is
// the element's own type), with no conversion.
bool readAsStored(Element element);
std::string_view toString(Element element);

// How a chunk's bytes become its elements, in order.
struct ChunkCodecs {
  enum class Compressor { None, Zstd, Zlib, Gzip, Blosc };
  Compressor compressor = Compressor::None;
  bool bigEndian = false;  // the elements' byte order once decompressed
  bool crc32c = false;     // v3: a 4-byte checksum follows the data
  // v3 sharding: each stored chunk (a shard) holds inner chunks of this
  // shape, each encoded by `inner`, with an index of (offset, size) pairs.
  std::vector<std::uint64_t> innerChunks;
  std::shared_ptr<ChunkCodecs> inner;
  std::shared_ptr<ChunkCodecs> index;
  bool indexAtEnd = true;
};

// One Zarr array, version 2 (.zarray) or 3 (zarr.json with node_type
// "array"), in a folder. Its metadata are read when it opens; its chunks
// when a box of it is read. A chunk that is not stored holds the fill value.
class ZarrArray {
 public:
  // Throws Error naming the metadata file for anything this reader cannot
  // take: F order, filters, transpose, unknown codecs or data types.
  static ZarrArray open(const std::filesystem::path& folder);

  const std::filesystem::path& folder() const { return folder_; }
  int zarrFormat() const { return format_; }
  const std::vector<std::uint64_t>& shape() const { return shape_; }
  const std::vector<std::uint64_t>& chunks() const { return chunks_; }
  Element element() const { return element_; }
  std::size_t elementSize() const;
  // v3's dimension_names; empty for v2.
  const std::vector<std::string>& dimensionNames() const { return dimensionNames_; }
  // The stored chunks' encoding, for messages: "blosc", "zstd", "none", "sharded zstd".
  std::string codecName() const;

  // Reads the box starting at `start` of `count` elements per dimension
  // (C order, the last dimension fastest) into `out` as `type`
  // (voxelTypeFor(element()) or float32). Chunks are decoded on up to
  // `threads` threads (0: one per core). `progress` gets the fraction of
  // chunks done; false stops the read (Error(Cancelled)).
  void readBox(const std::vector<std::uint64_t>& start, const std::vector<std::uint64_t>& count,
               VoxelType type, std::byte* out, unsigned threads = 0,
               const std::function<bool(double)>& progress = {}) const;
  // The elements of one chunk (chunk-shaped, in the stored element type,
  // native byte order) or empty when it is not stored.
  std::vector<std::byte> readChunk(const std::vector<std::uint64_t>& index) const;

 private:
  static ZarrArray openMetadata(const std::filesystem::path& folder);
  std::filesystem::path chunkPath(const std::vector<std::uint64_t>& index) const;
  std::vector<std::byte> decodeChunk(const ChunkCodecs& codecs, std::vector<std::byte> stored,
                                     const std::vector<std::uint64_t>& shape,
                                     const std::string& what) const;

  std::filesystem::path folder_;
  std::filesystem::path metadata_;
  int format_ = 2;
  std::vector<std::uint64_t> shape_, chunks_;
  Element element_ = Element::UInt8;
  double fill_ = 0.0;
  ChunkCodecs codecs_;
  std::string keyPrefix_;  // v3 default encoding: "c"
  char separator_ = '.';
  std::vector<std::string> dimensionNames_;
};

}  // namespace fluxel::zarr

// Zarr arrays, versions 2 and 3: the metadata, the chunk keys and the
// chunk codecs that OME-Zarr writers use.
//
// Read: C order; the data types of NumPy's integers and floats; fill values
// (numbers, "NaN", null as 0); v2 compressors null, blosc, zstd, zlib and
// gzip with no filters; v3 codecs bytes (either endian), zstd, blosc, gzip,
// crc32c (skipped, not checked) and sharding_indexed, and both chunk key
// encodings. Refused, naming the metadata file: F order, filters,
// transpose, and any other codec or data type.

#include "io/zarr/ZarrArray.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <mutex>
#include <type_traits>

#include <nlohmann/json.hpp>

#include "core/Error.h"
#include "core/Parallel.h"
#include "io/AtomicFile.h"
#include "io/Codecs.h"
#include "io/JsonText.h"

namespace fluxel::zarr {

namespace fs = std::filesystem;
using nlohmann::json;

json readJson(const fs::path& file) {
  // Metadata of a plate of thousands of wells stays well under this.
  constexpr std::size_t kMaxMetadataBytes = std::size_t{256} << 20;
  return parseJsonText<json>(readTextFile(file, kMaxMetadataBytes, "Zarr metadata file"), file);
}

VoxelType voxelTypeFor(Element element) {
  switch (element) {
    case Element::UInt8:
      return VoxelType::UInt8;
    case Element::UInt16:
      return VoxelType::UInt16;
    default:
      return VoxelType::Float32;
  }
}

bool readAsStored(Element element) {
  return element == Element::UInt8 || element == Element::UInt16 || element == Element::Float32;
}

std::string_view toString(Element element) {
  switch (element) {
    case Element::UInt8:
      return "uint8";
    case Element::Int8:
      return "int8";
    case Element::UInt16:
      return "uint16";
    case Element::Int16:
      return "int16";
    case Element::UInt32:
      return "uint32";
    case Element::Int32:
      return "int32";
    case Element::UInt64:
      return "uint64";
    case Element::Int64:
      return "int64";
    case Element::Float32:
      return "float32";
    case Element::Float64:
      return "float64";
  }
  return "?";
}

namespace {

std::size_t sizeOf(Element e) {
  switch (e) {
    case Element::UInt8:
    case Element::Int8:
      return 1;
    case Element::UInt16:
    case Element::Int16:
      return 2;
    case Element::UInt32:
    case Element::Int32:
    case Element::Float32:
      return 4;
    default:
      return 8;
  }
}

[[noreturn]] void refuse(const fs::path& file, const std::string& why) {
  throw Error(ErrorCode::Unsupported, file, why);
}

[[noreturn]] void bad(const fs::path& file, const std::string& why) {
  throw Error(ErrorCode::Corrupt, file, why);
}

std::vector<std::uint64_t> sizes(const json& j, const fs::path& file, const char* key) {
  if (!j.contains(key) || !j[key].is_array())
    bad(file, std::string("has no list \"") + key + "\"");
  std::vector<std::uint64_t> out;
  for (const json& v : j[key]) {
    if (!v.is_number_unsigned())
      bad(file, std::string("\"") + key + "\" holds " + v.dump() + ", not a size");
    out.push_back(v.get<std::uint64_t>());
  }
  return out;
}

// v2's NumPy type strings: "<u2", "|u1", ">f4".
std::pair<Element, bool> parseDtype(const json& dtype, const fs::path& file) {
  if (!dtype.is_string())
    refuse(file, "structured data types (" + dtype.dump() + ") are not volumes");
  const std::string s = dtype.get<std::string>();
  if (s.size() < 3)
    bad(file, "the data type \"" + s + "\" is not one NumPy writes");
  const bool big = s[0] == '>';
  const std::string kind = s.substr(1);
  static const std::pair<const char*, Element> kinds[] = {
      {"u1", Element::UInt8},   {"i1", Element::Int8},   {"u2", Element::UInt16},
      {"i2", Element::Int16},   {"u4", Element::UInt32}, {"i4", Element::Int32},
      {"u8", Element::UInt64},  {"i8", Element::Int64},  {"f4", Element::Float32},
      {"f8", Element::Float64}, {"b1", Element::UInt8},
  };
  for (const auto& [name, element] : kinds) {
    if (kind == name)
      return {element, big};
  }
  refuse(file, "the data type \"" + s + "\" is not one of a volume's (integers or floats)");
}

Element parseDataType(const json& type, const fs::path& file) {
  if (!type.is_string())
    refuse(file, "the data type " + type.dump() + " is not one of a volume's");
  const std::string s = type.get<std::string>();
  static const std::pair<const char*, Element> kinds[] = {
      {"uint8", Element::UInt8},     {"int8", Element::Int8},     {"uint16", Element::UInt16},
      {"int16", Element::Int16},     {"uint32", Element::UInt32}, {"int32", Element::Int32},
      {"uint64", Element::UInt64},   {"int64", Element::Int64},   {"float32", Element::Float32},
      {"float64", Element::Float64}, {"bool", Element::UInt8},
  };
  for (const auto& [name, element] : kinds) {
    if (s == name)
      return element;
  }
  refuse(file, "the data type \"" + s + "\" is not one of a volume's (integers or floats)");
}

double parseFill(const json& fill) {
  if (fill.is_number())
    return fill.get<double>();
  if (fill.is_boolean())
    return fill.get<bool>() ? 1.0 : 0.0;
  if (fill.is_string()) {
    const std::string s = fill.get<std::string>();
    if (s == "NaN")
      return std::numeric_limits<double>::quiet_NaN();
    if (s == "Infinity")
      return std::numeric_limits<double>::infinity();
    if (s == "-Infinity")
      return -std::numeric_limits<double>::infinity();
  }
  return 0.0;  // null: undefined, taken as 0
}

ChunkCodecs::Compressor compressorNamed(const std::string& id, const fs::path& file) {
  if (id == "blosc")
    return ChunkCodecs::Compressor::Blosc;
  if (id == "zstd")
    return ChunkCodecs::Compressor::Zstd;
  if (id == "zlib")
    return ChunkCodecs::Compressor::Zlib;
  if (id == "gzip")
    return ChunkCodecs::Compressor::Gzip;
  refuse(file, "the chunks are compressed with \"" + id +
                   "\"; this version reads blosc, zstd, zlib and gzip");
}

// A v3 codec list: array→bytes (bytes or sharding_indexed), then bytes→bytes.
ChunkCodecs parseCodecs(const json& list, const fs::path& file, bool insideShard = false) {
  if (!list.is_array() || list.empty())
    bad(file, "\"codecs\" is not a list of codecs");
  ChunkCodecs c;
  bool arrayToBytes = false;
  for (const json& codec : list) {
    const std::string name = codec.value("name", std::string());
    const json config = codec.value("configuration", json::object());
    if (name == "bytes") {
      c.bigEndian = config.value("endian", std::string("little")) == "big";
      arrayToBytes = true;
    } else if (name == "sharding_indexed") {
      if (insideShard)
        refuse(file, "the shards hold shards (nested sharding), which this version does not read");
      c.innerChunks = sizes(config, file, "chunk_shape");
      c.inner =
          std::make_shared<ChunkCodecs>(parseCodecs(config.value("codecs", json()), file, true));
      c.index = std::make_shared<ChunkCodecs>(parseCodecs(
          config.value("index_codecs", json::array({{{"name", "bytes"}}})), file, true));
      c.indexAtEnd = config.value("index_location", std::string("end")) != "start";
      arrayToBytes = true;
    } else if (name == "crc32c") {
      c.crc32c = true;
    } else if (name == "zstd" || name == "blosc" || name == "gzip") {
      if (c.compressor != ChunkCodecs::Compressor::None)
        refuse(file, "the chunks are compressed twice");
      c.compressor = compressorNamed(name, file);
    } else if (name == "transpose") {
      refuse(file,
             "the chunks are transposed (the \"transpose\" codec), which this version "
             "does not read");
    } else {
      refuse(file, "the chunks use the codec \"" + name + "\", which this version does not read");
    }
  }
  if (!arrayToBytes)
    bad(file, "\"codecs\" has no \"bytes\" codec");
  return c;
}

std::uint64_t product(const std::vector<std::uint64_t>& v) {
  std::uint64_t p = 1;
  for (std::uint64_t x : v) {
    if (x != 0 && p > std::numeric_limits<std::uint64_t>::max() / x)
      return std::numeric_limits<std::uint64_t>::max();
    p *= x;
  }
  return p;
}

void swapBytes(std::vector<std::byte>& bytes, std::size_t size) {
  if (size == 1)
    return;
  for (std::size_t i = 0; i + size <= bytes.size(); i += size)
    std::reverse(bytes.begin() + static_cast<std::ptrdiff_t>(i),
                 bytes.begin() + static_cast<std::ptrdiff_t>(i + size));
}

template <typename T>
T load(const std::byte* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

double elementAt(const std::byte* p, Element e) {
  switch (e) {
    case Element::UInt8:
      return static_cast<double>(load<std::uint8_t>(p));
    case Element::Int8:
      return static_cast<double>(load<std::int8_t>(p));
    case Element::UInt16:
      return static_cast<double>(load<std::uint16_t>(p));
    case Element::Int16:
      return static_cast<double>(load<std::int16_t>(p));
    case Element::UInt32:
      return static_cast<double>(load<std::uint32_t>(p));
    case Element::Int32:
      return static_cast<double>(load<std::int32_t>(p));
    case Element::UInt64:
      return static_cast<double>(load<std::uint64_t>(p));
    case Element::Int64:
      return static_cast<double>(load<std::int64_t>(p));
    case Element::Float32:
      return static_cast<double>(load<float>(p));
    case Element::Float64:
      return load<double>(p);
  }
  return 0.0;
}

// `n` elements of `e` from `in` written as `type` to `out`.
void convertRow(const std::byte* in, Element e, std::size_t n, VoxelType type, std::byte* out) {
  if (readAsStored(e) && type == voxelTypeFor(e)) {
    std::memcpy(out, in, n * sizeOf(e));
    return;
  }
  if (type != VoxelType::Float32)
    throw Error(ErrorCode::InvalidArgument, "a Zarr array is read as its own type or float32");
  const std::size_t step = sizeOf(e);
  for (std::size_t i = 0; i < n; ++i) {
    const float v = static_cast<float>(elementAt(in + i * step, e));
    std::memcpy(out + i * sizeof(float), &v, sizeof(float));
  }
}

// A fill value as a T: integers clamped to T's range (NaN as 0), floats to
// the finite range unless infinite or NaN.
template <typename T>
T fillAs(double fill) {
  if constexpr (std::is_integral_v<T>) {
    if (!(fill == fill))
      return T{0};
    if (fill <= static_cast<double>(std::numeric_limits<T>::lowest()))
      return std::numeric_limits<T>::lowest();
    if (fill >= static_cast<double>(std::numeric_limits<T>::max()))
      return std::numeric_limits<T>::max();
    return static_cast<T>(fill);
  } else {
    if (std::isfinite(fill))
      return static_cast<T>(std::clamp(fill, static_cast<double>(std::numeric_limits<T>::lowest()),
                                       static_cast<double>(std::numeric_limits<T>::max())));
    return static_cast<T>(fill);  // ±inf and NaN convert exactly
  }
}

void fillRow(double fill, std::size_t n, VoxelType type, std::byte* out) {
  visitVoxelType(type, [&](auto zero) {
    using T = decltype(zero);
    const T v = fillAs<T>(fill);
    for (std::size_t i = 0; i < n; ++i)
      std::memcpy(out + i * sizeof(T), &v, sizeof(T));
  });
}

// One element of the fill value, in the stored type.
void storeFill(Element e, double fill, std::byte* p) {
  const auto put = [p](auto v) { std::memcpy(p, &v, sizeof v); };
  switch (e) {
    case Element::UInt8:
      return put(fillAs<std::uint8_t>(fill));
    case Element::Int8:
      return put(fillAs<std::int8_t>(fill));
    case Element::UInt16:
      return put(fillAs<std::uint16_t>(fill));
    case Element::Int16:
      return put(fillAs<std::int16_t>(fill));
    case Element::UInt32:
      return put(fillAs<std::uint32_t>(fill));
    case Element::Int32:
      return put(fillAs<std::int32_t>(fill));
    case Element::UInt64:
      return put(fillAs<std::uint64_t>(fill));
    case Element::Int64:
      return put(fillAs<std::int64_t>(fill));
    case Element::Float32:
      return put(fillAs<float>(fill));
    case Element::Float64:
      return put(fill);
  }
}

}  // namespace

std::size_t ZarrArray::elementSize() const {
  return sizeOf(element_);
}

std::string ZarrArray::codecName() const {
  const auto one = [](const ChunkCodecs& c) -> std::string {
    switch (c.compressor) {
      case ChunkCodecs::Compressor::None:
        return "none";
      case ChunkCodecs::Compressor::Zstd:
        return "zstd";
      case ChunkCodecs::Compressor::Zlib:
        return "zlib";
      case ChunkCodecs::Compressor::Gzip:
        return "gzip";
      case ChunkCodecs::Compressor::Blosc:
        return "blosc";
    }
    return "?";
  };
  return codecs_.inner ? "sharded " + one(*codecs_.inner) : one(codecs_);
}

ZarrArray ZarrArray::open(const fs::path& folder) {
  try {
    return openMetadata(folder);
  } catch (const json::exception& e) {
    // A member of the wrong kind ("order": 1, "compressor": "zstd").
    std::error_code ec;
    const fs::path file =
        fs::exists(folder / ".zarray", ec) ? folder / ".zarray" : folder / "zarr.json";
    throw Error(ErrorCode::Corrupt, file,
                std::string("holds a member of the wrong kind: ") + e.what());
  }
}

ZarrArray ZarrArray::openMetadata(const fs::path& folder) {
  ZarrArray a;
  a.folder_ = folder;
  std::error_code ec;
  if (fs::exists(folder / ".zarray", ec)) {
    a.metadata_ = folder / ".zarray";
    const json j = readJson(a.metadata_);
    a.format_ = 2;
    a.shape_ = sizes(j, a.metadata_, "shape");
    a.chunks_ = sizes(j, a.metadata_, "chunks");
    auto [element, big] = parseDtype(j.value("dtype", json()), a.metadata_);
    a.element_ = element;
    a.codecs_.bigEndian = big;
    if (j.value("order", std::string("C")) != "C")
      refuse(a.metadata_, "the array is in F (column-major) order; this version reads C order");
    if (j.contains("filters") && !j["filters"].is_null() && !j["filters"].empty())
      refuse(a.metadata_, "the chunks pass through filters (" + j["filters"].dump() +
                              "), which this version does not read");
    const json compressor = j.value("compressor", json());
    if (!compressor.is_null())
      a.codecs_.compressor = compressorNamed(compressor.value("id", std::string()), a.metadata_);
    a.fill_ = parseFill(j.value("fill_value", json()));
    const std::string sep = j.value("dimension_separator", std::string("."));
    a.separator_ = sep == "/" ? '/' : '.';
  } else if (fs::exists(folder / "zarr.json", ec)) {
    a.metadata_ = folder / "zarr.json";
    const json j = readJson(a.metadata_);
    if (j.value("node_type", std::string()) != "array")
      bad(a.metadata_, "is a Zarr group, not an array");
    a.format_ = 3;
    a.shape_ = sizes(j, a.metadata_, "shape");
    const json grid = j.value("chunk_grid", json::object());
    if (grid.value("name", std::string()) != "regular")
      refuse(a.metadata_, "the chunk grid is not regular");
    a.chunks_ = sizes(grid.value("configuration", json::object()), a.metadata_, "chunk_shape");
    a.element_ = parseDataType(j.value("data_type", json()), a.metadata_);
    a.codecs_ = parseCodecs(j.value("codecs", json()), a.metadata_);
    a.fill_ = parseFill(j.value("fill_value", json()));
    const json keys = j.value("chunk_key_encoding", json::object());
    const std::string encoding = keys.value("name", std::string("default"));
    const json config = keys.value("configuration", json::object());
    if (encoding == "default") {
      a.keyPrefix_ = "c";
      a.separator_ = config.value("separator", std::string("/")) == "." ? '.' : '/';
    } else if (encoding == "v2") {
      a.separator_ = config.value("separator", std::string(".")) == "/" ? '/' : '.';
    } else {
      refuse(a.metadata_, "the chunk key encoding \"" + encoding + "\" is unknown");
    }
    if (j.contains("dimension_names") && j["dimension_names"].is_array()) {
      for (const json& n : j["dimension_names"])
        a.dimensionNames_.push_back(n.is_string() ? n.get<std::string>() : std::string());
    }
  } else {
    throw Error(ErrorCode::NotFound, folder, "holds no Zarr array (.zarray or zarr.json)");
  }
  if (a.shape_.empty() || a.chunks_.size() != a.shape_.size())
    bad(a.metadata_, "the chunk shape and the array's shape have different dimensions");
  for (std::size_t d = 0; d < a.chunks_.size(); ++d) {
    if (a.chunks_[d] == 0)
      bad(a.metadata_, "a chunk has no elements along dimension " + std::to_string(d));
  }
  if (a.codecs_.inner) {
    if (a.codecs_.innerChunks.size() != a.chunks_.size())
      bad(a.metadata_, "the inner chunks of a shard have other dimensions than the array");
    for (std::size_t d = 0; d < a.chunks_.size(); ++d) {
      if (a.codecs_.innerChunks[d] == 0 || a.chunks_[d] % a.codecs_.innerChunks[d] != 0)
        bad(a.metadata_, "the inner chunks do not divide a shard");
    }
  }
  // A chunk is decoded whole: its elements must be countable and addressable.
  if (product(a.chunks_) > (std::uint64_t{1} << 40) / a.elementSize())
    refuse(a.metadata_, "one chunk holds more than a terabyte");
  return a;
}

fs::path ZarrArray::chunkPath(const std::vector<std::uint64_t>& index) const {
  std::string key = keyPrefix_;
  for (std::uint64_t i : index) {
    if (!key.empty())
      key += separator_;
    key += std::to_string(i);
  }
  if (index.empty())
    key = keyPrefix_.empty() ? "0" : keyPrefix_;
  return folder_ / fs::path(key);
}

std::vector<std::byte> ZarrArray::decodeChunk(const ChunkCodecs& codecs,
                                              std::vector<std::byte> stored,
                                              const std::vector<std::uint64_t>& shape,
                                              const std::string& what) const {
  const std::size_t esize = elementSize();
  const std::size_t bytes = static_cast<std::size_t>(product(shape)) * esize;
  if (codecs.inner) {
    // A shard: its index of (offset, size) per inner chunk, then those chunks.
    std::vector<std::uint64_t> per(shape.size());
    for (std::size_t d = 0; d < shape.size(); ++d)
      per[d] = shape[d] / codecs.innerChunks[d];
    const std::size_t count = static_cast<std::size_t>(product(per));
    const std::size_t indexBytes = count * 16 + (codecs.index->crc32c ? 4 : 0);
    if (stored.size() < indexBytes)
      bad(folder_,
          what + " is shorter than its shard index (" + std::to_string(indexBytes) + " bytes)");
    const std::size_t indexAt = codecs.indexAtEnd ? stored.size() - indexBytes : 0;
    std::vector<std::byte> index(
        stored.begin() + static_cast<std::ptrdiff_t>(indexAt),
        stored.begin() + static_cast<std::ptrdiff_t>(indexAt + count * 16));
    if (codecs.index->bigEndian)
      swapBytes(index, 8);
    std::vector<std::byte> out(bytes);
    const std::size_t innerCount = static_cast<std::size_t>(product(codecs.innerChunks));
    const std::size_t innerRow = static_cast<std::size_t>(codecs.innerChunks.back()) * esize;
    std::vector<std::uint64_t> at(shape.size(), 0);
    for (std::size_t k = 0; k < count; ++k) {
      // The inner chunk's position, C order.
      std::size_t rest = k;
      for (std::size_t d = shape.size(); d-- > 0;) {
        at[d] = rest % per[d];
        rest /= per[d];
      }
      const std::uint64_t offset = load<std::uint64_t>(index.data() + k * 16);
      const std::uint64_t size = load<std::uint64_t>(index.data() + k * 16 + 8);
      std::vector<std::byte> inner;
      if (offset == std::numeric_limits<std::uint64_t>::max() &&
          size == std::numeric_limits<std::uint64_t>::max()) {
        inner.resize(innerCount * esize);
        for (std::size_t i = 0; i < innerCount; ++i)
          storeFill(element_, fill_, inner.data() + i * esize);
      } else {
        if (offset > stored.size() || size > stored.size() - offset)
          bad(folder_, what + ": inner chunk " + std::to_string(k) + " lies past the shard's end");
        std::vector<std::byte> part(stored.begin() + static_cast<std::ptrdiff_t>(offset),
                                    stored.begin() + static_cast<std::ptrdiff_t>(offset + size));
        inner = decodeChunk(*codecs.inner, std::move(part), codecs.innerChunks,
                            what + ", inner chunk " + std::to_string(k));
      }
      // Rows of the inner chunk into the shard (C order, the last dimension fastest).
      const std::size_t n = shape.size();
      const std::size_t rows = innerCount / static_cast<std::size_t>(codecs.innerChunks.back());
      std::vector<std::size_t> shardStride(n, 1);
      for (std::size_t d = n - 1; d-- > 0;)
        shardStride[d] = shardStride[d + 1] * static_cast<std::size_t>(shape[d + 1]);
      for (std::size_t r = 0; r < rows; ++r) {
        std::size_t left = r;
        std::size_t target = static_cast<std::size_t>(at[n - 1] * codecs.innerChunks[n - 1]);
        for (std::size_t d = n - 1; d-- > 0;) {
          const std::uint64_t pos = left % codecs.innerChunks[d];
          left /= static_cast<std::size_t>(codecs.innerChunks[d]);
          target += static_cast<std::size_t>(at[d] * codecs.innerChunks[d] + pos) * shardStride[d];
        }
        std::memcpy(out.data() + target * esize, inner.data() + r * innerRow, innerRow);
      }
    }
    return out;
  }
  if (codecs.crc32c) {
    if (stored.size() < 4)
      bad(folder_, what + " is shorter than its checksum");
    stored.resize(stored.size() - 4);
  }
  std::vector<std::byte> out;
  switch (codecs.compressor) {
    case ChunkCodecs::Compressor::None:
      if (stored.size() != bytes)
        bad(folder_, what + " holds " + std::to_string(stored.size()) + " bytes, not the " +
                         std::to_string(bytes) + " of a chunk");
      out = std::move(stored);
      break;
    case ChunkCodecs::Compressor::Zstd:
    case ChunkCodecs::Compressor::Zlib:
    case ChunkCodecs::Compressor::Gzip:
    case ChunkCodecs::Compressor::Blosc: {
      out.resize(bytes);
      const Codec codec = codecs.compressor == ChunkCodecs::Compressor::Zstd   ? Codec::Zstd
                          : codecs.compressor == ChunkCodecs::Compressor::Zlib ? Codec::Zlib
                          : codecs.compressor == ChunkCodecs::Compressor::Gzip ? Codec::Gzip
                                                                               : Codec::Blosc;
      decompress(codec, stored, out, folder_, what);
      break;
    }
  }
  if (codecs.bigEndian)
    swapBytes(out, esize);
  return out;
}

std::vector<std::byte> ZarrArray::readChunk(const std::vector<std::uint64_t>& index) const {
  const fs::path file = chunkPath(index);
  std::error_code ec;
  if (!fs::is_regular_file(file, ec))
    return {};
  const std::uintmax_t size = fs::file_size(file, ec);
  if (ec)
    throw Error(ErrorCode::Unreadable, file, "cannot read the chunk's size");
  const std::uint64_t limit = product(chunks_) * elementSize() * 2 + (1u << 20);
  if (size > limit && !codecs_.inner)
    bad(file, "the chunk file holds " + std::to_string(size) + " bytes, more than any chunk of " +
                  std::to_string(product(chunks_) * elementSize()) + " bytes encodes to");
  std::vector<std::byte> stored(static_cast<std::size_t>(size));
  std::ifstream in(file, std::ios::binary);
  if (!in.read(reinterpret_cast<char*>(stored.data()), static_cast<std::streamsize>(size)))
    throw Error(ErrorCode::Unreadable, file, "cannot read the chunk");
  try {
    return decodeChunk(codecs_, std::move(stored), chunks_, "the chunk");
  } catch (const Error& e) {
    if (e.path() == file)
      throw;
    throw Error(e.code(), file, e.reason());
  }
}

void ZarrArray::readBox(const std::vector<std::uint64_t>& start,
                        const std::vector<std::uint64_t>& count, VoxelType type, std::byte* out,
                        unsigned threads, const std::function<bool(double)>& progress) const {
  const std::size_t n = shape_.size();
  if (start.size() != n || count.size() != n)
    throw Error(ErrorCode::InvalidArgument, folder_, "a box of other dimensions than the array");
  for (std::size_t d = 0; d < n; ++d) {
    if (count[d] == 0 || start[d] > shape_[d] || count[d] > shape_[d] - start[d])
      throw Error(ErrorCode::InvalidArgument, folder_, "the box lies outside the array");
  }
  // The chunks the box touches, and the box's strides (C order).
  std::vector<std::uint64_t> first(n), chunkCount(n);
  for (std::size_t d = 0; d < n; ++d) {
    first[d] = start[d] / chunks_[d];
    chunkCount[d] = (start[d] + count[d] - 1) / chunks_[d] - first[d] + 1;
  }
  std::vector<std::size_t> boxStride(n, 1), chunkStride(n, 1);
  for (std::size_t d = n - 1; d-- > 0;) {
    boxStride[d] = boxStride[d + 1] * static_cast<std::size_t>(count[d + 1]);
    chunkStride[d] = chunkStride[d + 1] * static_cast<std::size_t>(chunks_[d + 1]);
  }
  const std::size_t total = static_cast<std::size_t>(product(chunkCount));
  const std::size_t outSize = bytesPerVoxel(type), esize = elementSize();
  std::atomic<std::size_t> done{0};
  std::mutex progressLock;
  std::atomic<bool> stop{false};
  parallelFor(0, total, threads, [&](std::size_t k) {
    if (stop.load())
      return;
    std::vector<std::uint64_t> index(n);
    std::size_t rest = k;
    for (std::size_t d = n; d-- > 0;) {
      index[d] = first[d] + rest % chunkCount[d];
      rest /= chunkCount[d];
    }
    const std::vector<std::byte> chunk = readChunk(index);
    // The overlap of this chunk with the box.
    std::vector<std::uint64_t> lo(n), hi(n);
    for (std::size_t d = 0; d < n; ++d) {
      lo[d] = std::max(start[d], index[d] * chunks_[d]);
      hi[d] = std::min(start[d] + count[d], (index[d] + 1) * chunks_[d]);
    }
    const std::size_t rowLength = static_cast<std::size_t>(hi[n - 1] - lo[n - 1]);
    std::vector<std::uint64_t> at = lo;
    while (true) {
      std::size_t target = 0, source = 0;
      for (std::size_t d = 0; d < n; ++d) {
        target += static_cast<std::size_t>(at[d] - start[d]) * boxStride[d];
        source += static_cast<std::size_t>(at[d] - index[d] * chunks_[d]) * chunkStride[d];
      }
      if (chunk.empty())
        fillRow(fill_, rowLength, type, out + target * outSize);
      else
        convertRow(chunk.data() + source * esize, element_, rowLength, type,
                   out + target * outSize);
      // The next row: count up the dimensions before the last.
      std::size_t d = n - 1;
      while (d-- > 0) {
        if (++at[d] < hi[d])
          break;
        at[d] = lo[d];
      }
      if (d == static_cast<std::size_t>(-1) || n == 1)
        break;
    }
    const std::size_t now = ++done;
    if (progress) {
      std::lock_guard<std::mutex> lock(progressLock);
      if (!stop.load() && !progress(static_cast<double>(now) / static_cast<double>(total)))
        stop = true;
    }
  });
  if (stop.load())
    throw Error(ErrorCode::Cancelled, folder_, "reading was cancelled");
}

}  // namespace fluxel::zarr

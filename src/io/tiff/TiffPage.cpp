#include "io/tiff/TiffPage.h"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "io/MemoryBudget.h"

namespace fluxel::tiff {

PageInfo readPageInfo(TiffFile& file) {
  TIFF* tif = file.get();
  PageInfo page;
  TIFFGetField(tif, TIFFTAG_IMAGEWIDTH, &page.width);
  TIFFGetField(tif, TIFFTAG_IMAGELENGTH, &page.height);
  TIFFGetFieldDefaulted(tif, TIFFTAG_BITSPERSAMPLE, &page.bitsPerSample);
  TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLEFORMAT, &page.sampleFormat);
  TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLESPERPIXEL, &page.samplesPerPixel);
  TIFFGetFieldDefaulted(tif, TIFFTAG_PLANARCONFIG, &page.planarConfig);
  TIFFGetFieldDefaulted(tif, TIFFTAG_COMPRESSION, &page.compression);
  TIFFGetFieldDefaulted(tif, TIFFTAG_SUBFILETYPE, &page.subfileType);
  page.tiled = TIFFIsTiled(tif) != 0;
  char* description = nullptr;
  if (TIFFGetField(tif, TIFFTAG_IMAGEDESCRIPTION, &description) == 1 && description) {
    page.description = description;
  }
  TIFFGetField(tif, TIFFTAG_XRESOLUTION, &page.xResolution);
  TIFFGetField(tif, TIFFTAG_YRESOLUTION, &page.yResolution);
  TIFFGetFieldDefaulted(tif, TIFFTAG_RESOLUTIONUNIT, &page.resolutionUnit);
  if (page.width == 0 || page.height == 0) {
    file.fail(ErrorCode::Corrupt,
              "page " + std::to_string(file.currentDirectory() + 1) + " has no width or height");
  }
  if (page.samplesPerPixel == 0)
    file.fail(ErrorCode::Corrupt, "samples per pixel is zero");
  return page;
}

VoxelType pageVoxelType(const TiffFile& file, const PageInfo& page) {
  const bool isInt =
      page.sampleFormat == SAMPLEFORMAT_UINT || page.sampleFormat == SAMPLEFORMAT_VOID;
  if (isInt && page.bitsPerSample == 8)
    return VoxelType::UInt8;
  if (isInt && page.bitsPerSample == 16)
    return VoxelType::UInt16;
  if (page.sampleFormat == SAMPLEFORMAT_IEEEFP && page.bitsPerSample == 32) {
    return VoxelType::Float32;
  }
  const char* kind = page.sampleFormat == SAMPLEFORMAT_INT      ? "signed integer"
                     : page.sampleFormat == SAMPLEFORMAT_IEEEFP ? "floating-point"
                                                                : "unsigned integer";
  file.fail(ErrorCode::Unsupported,
            std::to_string(page.bitsPerSample) + "-bit " + kind +
                " samples are not supported (8/16-bit unsigned integer and 32-bit float are)");
}

namespace {

struct Codec {
  const char* name;
  std::uint64_t maxRatio;
};

// The largest expansion of the codecs whose limit is known. Deflate: a
// 258-byte match coded in about two bits, 1032:1 (the zlib FAQ). LZW: a code
// of at least 9 bits stands for at most 4096 bytes, 3641:1. PackBits: two
// bytes repeat one byte up to 128 times, 64:1.
std::optional<Codec> codecLimit(std::uint16_t compression) {
  switch (compression) {
    case COMPRESSION_ADOBE_DEFLATE:
    case COMPRESSION_DEFLATE:
      return Codec{"deflate", 1032};
    case COMPRESSION_LZW:
      return Codec{"LZW", 3641};
    case COMPRESSION_PACKBITS:
      return Codec{"PackBits", 64};
    default:
      return std::nullopt;
  }
}

}  // namespace

void checkCompressedClaim(const TiffFile& file, const PageInfo& page) {
  const std::optional<Codec> codec = codecLimit(page.compression);
  if (!codec)
    return;
  TIFF* tif = file.get();
  const std::uint32_t blocks = page.tiled ? TIFFNumberOfTiles(tif) : TIFFNumberOfStrips(tif);
  std::uint64_t stored = 0;
  for (std::uint32_t i = 0; i < blocks; ++i)
    stored += TIFFGetStrileByteCount(tif, i);
  const std::uint64_t bytesPerSample = (page.bitsPerSample + 7u) / 8u;
  // In double: a doctored width × height may overflow 64 bits.
  const double claimed = static_cast<double>(page.width) * static_cast<double>(page.height) *
                         static_cast<double>(page.samplesPerPixel) *
                         static_cast<double>(bytesPerSample);
  const double room = static_cast<double>(stored) * static_cast<double>(codec->maxRatio);
  if (claimed > room) {
    // Not file.fail: libtiff's last message is about something else.
    throw Error(ErrorCode::Corrupt, file.path(),
                "page " + std::to_string(file.currentDirectory() + 1) + " claims " +
                    humanBytes(claimed) + " (" + std::to_string(page.width) + " × " +
                    std::to_string(page.height) + " pixels) from " +
                    humanBytes(static_cast<double>(stored)) + " of " + codec->name +
                    " data, more than " + codec->name + " can hold (at most " +
                    std::to_string(codec->maxRatio) + " to 1); the file's header is damaged");
  }
}

namespace {

// Copies sample `s` of interleaved pixels into a plane region.
void deinterleave(const std::byte* src, std::size_t pixels, std::size_t samples, std::size_t s,
                  std::size_t bytes, std::byte* dst) {
  for (std::size_t i = 0; i < pixels; ++i) {
    std::memcpy(dst + i * bytes, src + (i * samples + s) * bytes, bytes);
  }
}

// Places a decoded block (a strip or a tile, `blockW` pixels wide) into the
// destination planes, clipping at the image edge.
struct BlockPlacer {
  const PageInfo& page;
  std::size_t bytes;
  std::span<std::byte* const> destinations;

  void place(const std::byte* block, std::size_t blockW, std::size_t x0, std::size_t y0,
             std::size_t rows, std::size_t cols, std::size_t samplesInBlock,
             std::size_t firstSample) const {
    const std::size_t rowStride = blockW * samplesInBlock * bytes;
    for (std::size_t s = 0; s < samplesInBlock; ++s) {
      std::byte* plane = destinations[firstSample + s];
      if (!plane)
        continue;
      for (std::size_t r = 0; r < rows; ++r) {
        std::byte* dst = plane + ((y0 + r) * page.width + x0) * bytes;
        const std::byte* src = block + r * rowStride;
        if (samplesInBlock == 1) {
          std::memcpy(dst, src, cols * bytes);
        } else {
          deinterleave(src, cols, samplesInBlock, s, bytes, dst);
        }
      }
    }
  }
};

// A strip or tile that is staged before its samples are placed is sized by
// the header alone. Before that buffer exists, the block must be able to
// hold it: uncompressed, its bytes must lie in the file (libtiff replaces a
// byte count too small for the rows by the rows' size); compressed, its
// stored bytes at the codec's largest expansion. It must fit the memory
// budget too.
void checkStagedBlock(const TiffFile& file, const PageInfo& page, std::uint32_t block,
                      std::size_t want) {
  TIFF* tif = file.get();
  const std::string where = std::string(page.tiled ? "tile " : "strip ") + std::to_string(block) +
                            " of page " + std::to_string(file.currentDirectory() + 1);
  if (page.compression == COMPRESSION_NONE) {
    const std::uint64_t offset = TIFFGetStrileOffset(tif, block);
    std::error_code error;
    const std::uintmax_t size = std::filesystem::file_size(file.path(), error);
    if (!error && (offset > size || want > size - offset)) {
      file.fail(ErrorCode::Truncated, where + " needs " + humanBytes(static_cast<double>(want)) +
                                          " at offset " + std::to_string(offset) +
                                          ", past the end of the file (" + std::to_string(size) +
                                          " bytes)");
    }
  }
  if (const std::optional<Codec> codec = codecLimit(page.compression)) {
    const std::uint64_t stored = TIFFGetStrileByteCount(tif, block);
    if (static_cast<double>(stored) * static_cast<double>(codec->maxRatio) <
        static_cast<double>(want)) {
      file.fail(ErrorCode::Corrupt, where + " claims " + humanBytes(static_cast<double>(want)) +
                                        " from " + humanBytes(static_cast<double>(stored)) +
                                        " of " + codec->name + " data, more than " + codec->name +
                                        " can hold; the file's header is damaged");
    }
  }
  checkedByteCount(file.path(), {want}, ReadOptions{});
}

void readStrips(TiffFile& file, const PageInfo& page, std::size_t bytes,
                std::span<std::byte* const> destinations) {
  TIFF* tif = file.get();
  std::uint32_t rowsPerStrip = page.height;
  TIFFGetFieldDefaulted(tif, TIFFTAG_ROWSPERSTRIP, &rowsPerStrip);
  rowsPerStrip = std::clamp<std::uint32_t>(rowsPerStrip, 1, page.height);
  const bool planar = page.planarConfig == PLANARCONFIG_SEPARATE;
  const std::size_t samplesInStrip = planar ? 1 : page.samplesPerPixel;
  const std::size_t stripsPerSample = (page.height + rowsPerStrip - 1) / rowsPerStrip;
  const std::size_t rowBytes = std::size_t{page.width} * samplesInStrip * bytes;
  const BlockPlacer placer{page, bytes, destinations};
  // One sample straight into its plane needs no staging buffer: libtiff
  // decodes into our memory directly.
  std::vector<std::byte> staging;
  if (!planar && page.samplesPerPixel == 1 && !destinations[0])
    return;
  for (std::size_t s = 0; s < (planar ? page.samplesPerPixel : 1); ++s) {
    if (planar && !destinations[s])
      continue;
    for (std::size_t i = 0; i < stripsPerSample; ++i) {
      const std::size_t y0 = i * rowsPerStrip;
      const std::size_t rows = std::min<std::size_t>(rowsPerStrip, page.height - y0);
      const std::size_t want = rows * rowBytes;
      const auto strip = static_cast<uint32_t>(s * stripsPerSample + i);
      std::byte* target = nullptr;
      if (samplesInStrip == 1) {
        target = destinations[s] + y0 * rowBytes;
      } else {
        checkStagedBlock(file, page, strip, want);
        staging.resize(want);
        target = staging.data();
      }
      const tmsize_t got = TIFFReadEncodedStrip(tif, strip, target, static_cast<tmsize_t>(want));
      if (got < 0 || static_cast<std::size_t>(got) < want) {
        file.fail(got < 0 ? ErrorCode::Corrupt : ErrorCode::Truncated,
                  "cannot decode strip " + std::to_string(strip) + " of page " +
                      std::to_string(file.currentDirectory() + 1));
      }
      if (samplesInStrip > 1)
        placer.place(target, page.width, 0, y0, rows, page.width, samplesInStrip, 0);
    }
  }
}

void readTiles(TiffFile& file, const PageInfo& page, std::size_t bytes,
               std::span<std::byte* const> destinations) {
  TIFF* tif = file.get();
  std::uint32_t tileW = 0, tileH = 0;
  TIFFGetField(tif, TIFFTAG_TILEWIDTH, &tileW);
  TIFFGetField(tif, TIFFTAG_TILELENGTH, &tileH);
  if (tileW == 0 || tileH == 0)
    file.fail(ErrorCode::Corrupt, "tile size is zero");
  const bool planar = page.planarConfig == PLANARCONFIG_SEPARATE;
  const std::size_t samplesInTile = planar ? 1 : page.samplesPerPixel;
  const tmsize_t tileBytes = TIFFTileSize(tif);
  if (tileBytes <= 0)
    file.fail(ErrorCode::Corrupt, "invalid tile size");
  checkStagedBlock(file, page, 0, static_cast<std::size_t>(tileBytes));
  std::vector<std::byte> tile(static_cast<std::size_t>(tileBytes));
  const BlockPlacer placer{page, bytes, destinations};
  for (std::uint16_t s = 0; s < (planar ? page.samplesPerPixel : 1); ++s) {
    if (planar && !destinations[s])
      continue;
    for (std::uint32_t y = 0; y < page.height; y += tileH) {
      for (std::uint32_t x = 0; x < page.width; x += tileW) {
        const uint32_t index = TIFFComputeTile(tif, x, y, 0, s);
        if (TIFFReadEncodedTile(tif, index, tile.data(), tileBytes) < 0) {
          file.fail(ErrorCode::Corrupt, "cannot decode tile " + std::to_string(index) +
                                            " of page " +
                                            std::to_string(file.currentDirectory() + 1));
        }
        const std::size_t rows = std::min<std::size_t>(tileH, page.height - y);
        const std::size_t cols = std::min<std::size_t>(tileW, page.width - x);
        placer.place(tile.data(), tileW, x, y, rows, cols, samplesInTile, planar ? s : 0);
      }
    }
  }
}

}  // namespace

void readPlanes(TiffFile& file, const PageInfo& page, VoxelType type,
                std::span<std::byte* const> destinations) {
  if (destinations.size() != page.samplesPerPixel) {
    file.fail(ErrorCode::Inconsistent, "internal: destination count differs from samples");
  }
  const std::size_t bytes = bytesPerVoxel(type);
  if (page.tiled) {
    readTiles(file, page, bytes, destinations);
  } else {
    readStrips(file, page, bytes, destinations);
  }
}

}  // namespace fluxel::tiff

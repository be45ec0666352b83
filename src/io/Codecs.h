#pragma once

#include <cstddef>
#include <filesystem>
#include <span>
#include <string_view>
#include <vector>

namespace fluxel {

// The compressions of blocks in the vendor formats: CZI's Zstd0/Zstd1,
// ND2's zlib frames, Zarr's chunks.
enum class Codec {
  Zstd,   // one or more zstd frames
  Zlib,   // a zlib stream (RFC 1950)
  Gzip,   // a gzip member (RFC 1952)
  Blosc,  // a Blosc 1 chunk (any of its inner codecs and shuffles)
};

// The most bytes a codec can make of one compressed byte: deflate's
// 1032:1; zstd's RLE blocks 32768:1 (a 128 KiB block from 4 bytes). Blosc
// states its sizes in its header, which must agree with the block.
double maxExpansion(Codec codec);

// Decompresses `in` into `out`, which it must fill exactly. A claim larger
// than `in` could expand to is refused before decoding (Error(Corrupt)),
// and so is damaged data or a stream of another length: each error names
// `file` and `what` the block is ("subblock 12").
void decompress(Codec codec, std::span<const std::byte> in, std::span<std::byte> out,
                const std::filesystem::path& file, std::string_view what);

// Compresses `in` as one block that decompress() reads back: zstd at
// `level` (1..19), zlib at `level` (1..9), Blosc with zstd inside at
// `level` (1..9), its bytes shuffled by `typeSize`. Gzip is not written.
std::vector<std::byte> compress(Codec codec, std::span<const std::byte> in, int level,
                                std::size_t typeSize = 1);

}  // namespace fluxel

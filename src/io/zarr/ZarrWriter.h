#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "core/Volume.h"

namespace fluxel::zarr {

// How the chunks of a written array are stored.
enum class Compression { None, Zstd, Blosc };  // Blosc: zstd inside, bytes shuffled
struct WriteCodec {
  Compression compression = Compression::Zstd;
  int level = 3;  // zstd 1..19; Blosc 1..9
};

// One Zarr v2 array being written: C order, chunk keys separated by "/"
// (as NGFF 0.4 asks), fill value 0. The constructor writes .zarray; chunks
// are written whole (edge chunks padded with zeros, as Zarr stores them),
// and a chunk of zeros only is not written at all (it reads as the fill
// value). Its methods may be called from several threads at once for
// different chunks.
class ArrayWriter {
 public:
  ArrayWriter(std::filesystem::path folder, std::vector<std::uint64_t> shape,
              std::vector<std::uint64_t> chunks, VoxelType type, WriteCodec codec);

  const std::filesystem::path& folder() const { return folder_; }
  const std::vector<std::uint64_t>& shape() const { return shape_; }
  const std::vector<std::uint64_t>& chunks() const { return chunks_; }

  // Writes the chunks that hold `planes` planes (x fastest, of the array's
  // x and y size and type) of one (t, c) whose leading indices (all but z,
  // y, x) are `leading`, starting at plane `z0`, a multiple of the chunk
  // depth; `planes` is a multiple of the chunk depth, or reaches the
  // array's last plane. Chunks are compressed and written on up to
  // `threads` threads (0: one per core). Returns the bytes written.
  std::uint64_t writeSlab(const std::vector<std::uint64_t>& leading, std::uint64_t z0,
                          const std::byte* voxels, std::uint64_t planes,
                          unsigned threads = 0) const;

 private:
  std::uint64_t writeChunk(const std::vector<std::uint64_t>& index,
                           const std::vector<std::byte>& data) const;

  std::filesystem::path folder_;
  std::vector<std::uint64_t> shape_, chunks_;
  VoxelType type_;
  WriteCodec codec_;
};

// One channel's OME metadata ("omero").
struct NgffChannel {
  std::string label;
  glm::vec3 color{1.0f};
  glm::dvec2 window{0.0, 255.0};  // the display range
  glm::dvec2 limits{0.0, 255.0};  // the type's range
};

// The metadata of an NGFF 0.4 image: axes (t when `timeAxis`), c, z, y, x.
struct NgffImage {
  std::string name;
  bool timeAxis = false;
  std::string unit;                   // of space, as Fluxel names it ("µm")
  std::vector<glm::dvec3> spacing;    // per level, x, y, z
  std::vector<std::string> paths;     // per level: "0", "1", …
  std::string downsampling = "mean";  // "mean" or "mode"
  std::vector<NgffChannel> channels;
};

// Writes the group's .zgroup and its .zattrs (multiscales and omero).
void writeNgffGroup(const std::filesystem::path& root, const NgffImage& image);

// The UDUNITS-2 name NGFF uses for a length unit of Fluxel's ("µm" →
// "micrometer"); nullopt for one it does not know.
std::optional<std::string> ngffUnit(const std::string& unit);

}  // namespace fluxel::zarr

// NRRD writer: the text header written here, the voxels through zlib's gzip
// stream (teem reads "encoding: gzip" as one gzip member).
#include "io/NrrdWriter.h"

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <zlib.h>

#include "core/Error.h"
#include "io/AtomicFile.h"

namespace fluxel {

namespace {

const char* nrrdType(VoxelType type) {
  switch (type) {
    case VoxelType::UInt8:
      return "uint8";
    case VoxelType::UInt16:
      return "uint16";
    case VoxelType::Float32:
      return "float";
  }
  return "uint8";
}

std::string header(const Volume& v) {
  const Extent e = v.extent();
  char line[256];
  std::string text = "NRRD0004\n";
  text += "# fluxel\n";
  text += std::string("type: ") + nrrdType(v.type()) + "\n";
  text += "dimension: 3\n";
  std::snprintf(line, sizeof line, "sizes: %zu %zu %zu\n", e.x, e.y, e.z);
  text += line;
  const glm::dvec3 s = v.spacing();
  std::snprintf(line, sizeof line, "spacings: %.17g %.17g %.17g\n", s.x, s.y, s.z);
  text += line;
  if (!v.unit().empty()) {
    const std::string u = "\"" + v.unit() + "\"";
    text += "units: " + u + " " + u + " " + u + "\n";
  }
  if (v.type() != VoxelType::UInt8)
    text += "endian: little\n";
  text += "encoding: gzip\n\n";
  return text;
}

struct CloseFile {
  void operator()(FILE* f) const { std::fclose(f); }
};

}  // namespace

void writeNrrd(const Volume& volume, const std::filesystem::path& path) {
  if (volume.empty())
    throw Error(ErrorCode::InvalidArgument, path, "no voxels to write");
  if (volume.unit().find_first_of("\"\n") != std::string::npos)
    throw Error(ErrorCode::InvalidArgument, path, "the unit cannot be written in a NRRD header");
  writeFileAtomically(path, [&](const std::filesystem::path& temp) {
    auto fail = [&](const std::string& what) { throw Error(ErrorCode::WriteFailed, path, what); };
    std::unique_ptr<FILE, CloseFile> file(std::fopen(temp.c_str(), "wb"));
    if (!file)
      fail("cannot create the file");
    const std::string text = header(volume);
    if (std::fwrite(text.data(), 1, text.size(), file.get()) != text.size())
      fail("writing the header failed (disk full?)");
    z_stream z{};
    // 15 window bits + 16: a gzip member rather than a zlib stream.
    if (deflateInit2(&z, 1, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK)
      fail("cannot start the compressor");
    struct End {
      z_stream* z;
      ~End() { deflateEnd(z); }
    } end{&z};
    const auto bytes = volume.bytes();
    std::vector<unsigned char> out(1 << 20);
    std::size_t offset = 0;
    int flush = Z_NO_FLUSH;
    do {
      const std::size_t chunk = std::min<std::size_t>(bytes.size() - offset, 1 << 30);
      z.next_in = reinterpret_cast<Bytef*>(const_cast<std::byte*>(bytes.data() + offset));
      z.avail_in = static_cast<uInt>(chunk);
      offset += chunk;
      flush = offset == bytes.size() ? Z_FINISH : Z_NO_FLUSH;
      do {
        z.next_out = out.data();
        z.avail_out = static_cast<uInt>(out.size());
        if (deflate(&z, flush) == Z_STREAM_ERROR)
          fail("compressing the voxels failed");
        const std::size_t have = out.size() - z.avail_out;
        if (std::fwrite(out.data(), 1, have, file.get()) != have)
          fail("writing the voxels failed (disk full?)");
      } while (z.avail_out == 0);
    } while (flush != Z_FINISH);
    if (std::fflush(file.get()) != 0)
      fail("writing the voxels failed (disk full?)");
  });
}

}  // namespace fluxel

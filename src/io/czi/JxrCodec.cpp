#include "io/czi/JxrCodec.h"

#include <cstdint>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpedantic"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wold-style-cast"
#pragma GCC diagnostic ignored "-Wshadow"
#include <JXRGlue.h>
#pragma GCC diagnostic pop
// jxrlib defines min and max as macros, which would replace std::min and std::max.
#undef min
#undef max

#include "core/Error.h"
#include "io/BinaryFile.h"

namespace fluxel {

namespace {

bool samePixelFormat(const PKPixelFormatGUID& a, const PKPixelFormatGUID& b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

struct JxrDecoder {
  WMPStream* stream = nullptr;
  PKImageDecode* decode = nullptr;
  ~JxrDecoder() {
    if (decode)
      decode->Release(&decode);
    if (stream)
      stream->Close(&stream);
  }
};

}  // namespace

void decodeJpegXrHere(std::span<std::byte> in, std::size_t width, std::size_t height,
                      VoxelType type, std::size_t samples, std::span<std::byte> out,
                      const std::filesystem::path& file, std::string_view what) {
  const std::string block(what);
  auto fail = [&](const std::string& reason) {
    throw Error(ErrorCode::Corrupt, file, block + ": JPEG-XR data " + reason);
  };
  if (in.empty())
    fail("is empty");
  // jxrlib trusts the container's directory (it reads on past a failed read), so the
  // container's magic and its directory of tags are checked to lie within the data first.
  ByteReader container(in, file, block + " JPEG-XR container");
  if (in.size() < 8 || container.u16() != 0x4949 || container.u8() != 0xbc)
    fail("does not start with the JPEG-XR signature");
  container.u8();  // version
  const std::uint32_t directory = container.u32();
  if (directory < 8 || std::uint64_t(directory) + 2 > in.size())
    fail("places its directory of tags outside the data");
  container.seek(directory);
  const std::uint16_t tags = container.u16();
  if (tags == 0 || std::uint64_t(directory) + 2 + 12 * std::uint64_t(tags) + 4 > in.size())
    fail("has a directory of tags that does not fit the data");
  for (std::uint16_t i = 0; i < tags; ++i) {
    container.u16();  // tag
    const std::uint16_t kind = container.u16();
    const std::uint32_t count = container.u32();
    const std::uint32_t value = container.u32();
    static const std::uint8_t sizes[] = {0, 1, 1, 2, 4, 8, 1, 1, 2, 4, 8, 4, 8};
    const std::uint64_t bytes = kind < std::size(sizes) ? std::uint64_t(sizes[kind]) * count : 0;
    if (kind == 0 || kind >= std::size(sizes) ||
        (bytes > 4 && std::uint64_t(value) + bytes > in.size()))
      fail("has a damaged tag " + std::to_string(i) + " in its directory");
  }
  JxrDecoder d;
  if (Failed(CreateWS_Memory(&d.stream, in.data(), in.size())))
    fail("could not be opened");
  if (Failed(PKImageDecode_Create_WMP(&d.decode)))
    fail("could not be opened");
  if (Failed(d.decode->Initialize(d.decode, d.stream)))
    fail("is damaged (its header does not decode)");
  I32 w = 0, h = 0;
  d.decode->GetSize(d.decode, &w, &h);
  if (w <= 0 || h <= 0 || static_cast<std::size_t>(w) != width ||
      static_cast<std::size_t>(h) != height) {
    throw Error(ErrorCode::Inconsistent, file,
                block + " holds a JPEG-XR image of " + std::to_string(w) + "×" + std::to_string(h) +
                    " pixels, but the directory says " + std::to_string(width) + "×" +
                    std::to_string(height));
  }
  PKPixelFormatGUID format;
  d.decode->GetPixelFormat(d.decode, &format);
  bool swapRB = false;
  bool known = false;
  if (samples == 1) {
    known =
        (type == VoxelType::UInt8 && samePixelFormat(format, GUID_PKPixelFormat8bppGray)) ||
        (type == VoxelType::UInt16 && samePixelFormat(format, GUID_PKPixelFormat16bppGray)) ||
        (type == VoxelType::Float32 && samePixelFormat(format, GUID_PKPixelFormat32bppGrayFloat));
  } else if (type == VoxelType::UInt8) {
    known = samePixelFormat(format, GUID_PKPixelFormat24bppBGR);
    swapRB = samePixelFormat(format, GUID_PKPixelFormat24bppRGB);
  } else if (type == VoxelType::UInt16) {
    swapRB = samePixelFormat(format, GUID_PKPixelFormat48bppRGB);
  }
  if (!known && !swapRB) {
    throw Error(ErrorCode::Unsupported, file,
                block + " holds a JPEG-XR image of a pixel format other than its pixel type");
  }
  const std::size_t bps = bytesPerVoxel(type);
  const std::size_t stride = width * samples * bps;
  if (out.size() != stride * height)
    fail("does not fit the subblock");
  // The decoder works in macroblocks of 16 rows and may fill whole ones.
  std::vector<std::byte> rows(stride * ((height + 15) / 16 * 16));
  const PKRect rect{0, 0, w, h};
  if (Failed(d.decode->Copy(d.decode, &rect, reinterpret_cast<U8*>(rows.data()),
                            static_cast<U32>(stride))))
    fail("is damaged");
  std::memcpy(out.data(), rows.data(), out.size());
  if (swapRB) {
    for (std::size_t i = 0; i < width * height; ++i) {
      std::byte* p = out.data() + i * 3 * bps;
      for (std::size_t b = 0; b < bps; ++b)
        std::swap(p[b], p[2 * bps + b]);
    }
  }
}

}  // namespace fluxel

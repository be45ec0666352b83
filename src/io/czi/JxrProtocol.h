#pragma once

// What the readers (JxrDecode.cpp) and the JPEG-XR helper (JxrHelper.cpp)
// say to each other over their socket, in the machine's byte order: a
// request header, the subblock's description (`whatSize` bytes, for error
// messages) and its JPEG-XR stream (`inSize` bytes); a response header,
// then `size` bytes: the decoded pixels, or the error's reason as text.
#include <cstdint>

namespace fluxel::jxr {

constexpr std::uint32_t kMagic = 0x52584a46;  // "FJXR"
// The most a request may carry: more is a broken request, not a subblock.
constexpr std::uint64_t kMaxStream = std::uint64_t{1} << 32;
constexpr std::uint64_t kMaxPixels = std::uint64_t{1} << 36;
constexpr std::uint64_t kMaxWhat = 4096;

struct Request {
  std::uint32_t magic = kMagic;
  std::uint32_t type = 0;  // VoxelType
  std::uint64_t width = 0, height = 0, samples = 0;
  std::uint64_t whatSize = 0, inSize = 0, outSize = 0;
};

struct Response {
  std::uint32_t failed = 0;  // 0: `size` bytes of pixels follow; else the reason
  std::uint32_t code = 0;    // ErrorCode when failed
  std::uint64_t size = 0;
};

}  // namespace fluxel::jxr

#include "io/czi/JxrDecode.h"

#include <algorithm>
#include <cstdint>
#include <string>

#include "core/Error.h"
#include "io/HelperProcess.h"
#include "io/czi/JxrProtocol.h"

namespace fluxel {

namespace {

namespace fs = std::filesystem;

// How long one image may take to decode before its helper is given up.
constexpr int kDecodeSeconds = 60;

helper::Pool& pool() {
  static helper::Pool helpers;
  return helpers;
}

helper::Process start(const fs::path& file, const std::string& what) {
#ifdef FLUXEL_JXR_HELPER_BUILT
  const char* built = FLUXEL_JXR_HELPER_BUILT;
#else
  const char* built = nullptr;
#endif
  return helper::startFor({"FLUXEL_JXR_HELPER", "fluxel-jxr", built, "JPEG-XR", kDecodeSeconds},
                          file, what + " is JPEG-XR, which is decoded", what);
}

}  // namespace

void decodeJpegXr(std::span<const std::byte> in, std::size_t width, std::size_t height,
                  VoxelType type, std::size_t samples, std::span<std::byte> out,
                  const std::filesystem::path& file, std::string_view what) {
  const std::string block(what);
  if (in.size() > jxr::kMaxStream || out.size() > jxr::kMaxPixels) {
    throw Error(ErrorCode::Unsupported, file,
                block + " is a JPEG-XR image too large to decode (" + std::to_string(in.size()) +
                    " bytes)");
  }
  helper::Process h;
  if (!pool().take(h))
    h = start(file, block);
  jxr::Request request;
  request.type = static_cast<std::uint32_t>(type);
  request.width = width;
  request.height = height;
  request.samples = samples;
  request.whatSize = std::min<std::size_t>(block.size(), jxr::kMaxWhat);
  request.inSize = in.size();
  request.outSize = out.size();
  jxr::Response response;
  std::string reason;
  auto exchange = [&] {
    if (!helper::sendAll(h.socket, &request, sizeof request) ||
        !helper::sendAll(h.socket, block.data(), static_cast<std::size_t>(request.whatSize)) ||
        !helper::sendAll(h.socket, in.data(), in.size()) ||
        !helper::receiveAll(h.socket, &response, sizeof response))
      return false;
    if (!response.failed)
      return response.size == out.size() && helper::receiveAll(h.socket, out.data(), out.size());
    if (response.size > jxr::kMaxWhat + 1024)
      return false;
    reason.resize(response.size);
    return helper::receiveAll(h.socket, reason.data(), reason.size());
  };
  const bool answered = exchange();
  if (!answered) {
    // The helper crashed on this stream, or stopped answering: damaged
    // data (the helper itself is tested on valid streams).
    helper::retire(h);
    throw Error(ErrorCode::Corrupt, file,
                block +
                    ": JPEG-XR data is damaged: the decoder (jxrlib) crashed on it or did "
                    "not finish");
  }
  pool().give(h);
  if (response.failed) {
    const bool known = response.code <= static_cast<std::uint32_t>(ErrorCode::Cancelled);
    throw Error(known ? static_cast<ErrorCode>(response.code) : ErrorCode::Corrupt, file, reason);
  }
}

}  // namespace fluxel

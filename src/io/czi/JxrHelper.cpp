// fluxel-jxr: decodes JPEG-XR images for the readers in a process of its
// own (io/czi/JxrDecode.h), one request after another on standard input,
// each answered on standard output (one socket), until the input ends.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "core/Error.h"
#include "core/VoxelType.h"
#include "io/HelperProcess.h"
#include "io/czi/JxrCodec.h"
#include "io/czi/JxrProtocol.h"

int main() {
  using namespace fluxel;
  for (;;) {
    jxr::Request request;
    if (!helper::receiveAll(STDIN_FILENO, &request, sizeof request))
      return 0;  // the reader closed the socket: done
    if (request.magic != jxr::kMagic || request.whatSize > jxr::kMaxWhat ||
        request.inSize > jxr::kMaxStream || request.outSize > jxr::kMaxPixels ||
        request.type > static_cast<std::uint32_t>(VoxelType::Float32))
      return 2;
    std::string what(request.whatSize, '\0');
    std::vector<std::byte> in(request.inSize), out(request.outSize);
    if (!helper::receiveAll(STDIN_FILENO, what.data(), what.size()) ||
        !helper::receiveAll(STDIN_FILENO, in.data(), in.size()))
      return 0;
    jxr::Response response;
    std::string reason;
    try {
      decodeJpegXrHere(in, request.width, request.height, static_cast<VoxelType>(request.type),
                       request.samples, out, {}, what);
    } catch (const Error& e) {
      response.failed = 1;
      response.code = static_cast<std::uint32_t>(e.code());
      reason = e.reason();
    } catch (const std::exception& e) {
      response.failed = 1;
      response.code = static_cast<std::uint32_t>(ErrorCode::Corrupt);
      reason = what + ": JPEG-XR data could not be decoded (" + e.what() + ")";
    }
    response.size = response.failed ? reason.size() : out.size();
    if (!helper::sendAll(STDOUT_FILENO, &response, sizeof response) ||
        !helper::sendAll(STDOUT_FILENO,
                         response.failed ? static_cast<const void*>(reason.data())
                                         : static_cast<const void*>(out.data()),
                         response.size))
      return 0;
  }
}

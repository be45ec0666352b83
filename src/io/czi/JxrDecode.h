#pragma once

// JPEG-XR decoding for the readers, in a helper process. jxrlib is not
// hardened against damaged streams: some read out of bounds and crash it.
// The decoding therefore runs in fluxel-jxr (JxrHelper.cpp), a small
// program that decodes one image per request over a socket: a stream that
// crashes it (or does not finish within a minute) becomes an error naming
// the file and the subblock, and the next image gets a new helper. Helpers
// are kept for the next images (started once, not per image) and as many
// run as images are decoded at once.
#include <cstddef>
#include <filesystem>
#include <span>
#include <string_view>

#include "core/VoxelType.h"

namespace fluxel {

// As decodeJpegXrHere (io/czi/JxrCodec.h), in a helper. The helper is the
// program named by FLUXEL_JXR_HELPER, else fluxel-jxr beside the running
// program, else the one this build made.
void decodeJpegXr(std::span<const std::byte> in, std::size_t width, std::size_t height,
                  VoxelType type, std::size_t samples, std::span<std::byte> out,
                  const std::filesystem::path& file, std::string_view what);

}  // namespace fluxel

#pragma once

// JPEG-XR decoding with jxrlib, in the calling process. Only the helper
// program fluxel-jxr (JxrHelper.cpp) calls it: jxrlib is not hardened
// against damaged streams (it can read out of bounds and crash), so readers
// decode through io/czi/JxrDecode.h, which runs it in that helper.
#include <cstddef>
#include <filesystem>
#include <span>
#include <string_view>

#include "core/VoxelType.h"

namespace fluxel {

// Decodes one JPEG-XR image (a subblock of compression 4) of `width` × `height` pixels into
// `out`, `samples` values of `type` per pixel (1 for grey, 3 for B G R), rows packed. ZEN
// writes grey images as 8bppGray, 16bppGray or 32bppGrayFloat and colour ones as 24bppBGR
// or 48bppRGB; the image's size and format must agree with the directory, and RGB images are
// swapped to the B G R order of colour subblocks. Throws Error naming `file` and `what`.
// `in` is not changed; jxrlib's stream API takes it as a non-const pointer.
void decodeJpegXrHere(std::span<std::byte> in, std::size_t width, std::size_t height,
                      VoxelType type, std::size_t samples, std::span<std::byte> out,
                      const std::filesystem::path& file, std::string_view what);

}  // namespace fluxel

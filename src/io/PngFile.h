#pragma once

#include <filesystem>

#include "core/Image.h"

namespace fluxel {

// Writes an RGBA PNG atomically (temporary file, then rename).
void writePng(const Image& image, const std::filesystem::path& path);
// Reads a PNG as RGBA; throws Error naming the file.
Image readPng(const std::filesystem::path& path);

}  // namespace fluxel

#pragma once

#include <filesystem>

#include "core/Dataset.h"

namespace fluxel {

// Writes the dataset as an ImageJ hyperstack (channels, slices, frames,
// spacing, unit and channel LUTs) that Fiji, tifffile and fluxel read back
// exactly. The file appears atomically: a temporary file is renamed over the
// target only once it is complete.
void writeImageJHyperstack(const Dataset& dataset, const std::filesystem::path& path);

}  // namespace fluxel

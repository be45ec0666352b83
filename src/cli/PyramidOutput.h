#pragma once

#include <cstddef>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "core/SlabSource.h"

namespace fluxel::cli {

// The options of an OME-Zarr pyramid written by `convert` and `sample --zarr`.
struct PyramidCliOptions {
  std::string chunks = "64";  // N or Z,Y,X
  std::string compression = "zstd";
  std::optional<int> compressionLevel;
  std::string downsample = "mean";
  std::optional<std::size_t> levels;
  unsigned threads = 0;
  bool overwrite = false;
};

void addPyramidOptions(CLI::App& cmd, PyramidCliOptions& options);

// Writes the pyramid with a progress bar; Ctrl+C cancels it, leaving no
// store. Prints what was written.
void writePyramidWithProgress(const SlabSeries& series, const std::string& output,
                              const PyramidCliOptions& options);

}  // namespace fluxel::cli

#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

namespace fluxel::tiff {

// How much of a TIFF file's structure lies inside the file. libtiff stops
// at a directory past the end and drops a tag whose data lie past it
// without a word, so a cut file would open as whatever is left; this walks
// the chain of directories (classic and BigTIFF) itself and checks every
// directory, every tag's data and every strip and tile against the size.
struct TiffStructure {
  std::uint64_t fileSize = 0;
  // Pages, from the first, whose directory and pixel data lie in the file
  // (other tags' data, such as a description, may be lost).
  std::size_t completePages = 0;
  // The first thing that lies past the end, in words ("page 2 at offset
  // 168224 lies past the end of the file (57583 bytes)"); unset when the
  // whole chain is in the file.
  std::optional<std::string> problem;
};

// Reads the header and the directories of `path`. A header too short to
// name the first directory is left to libtiff (no problem reported).
TiffStructure scanStructure(const std::filesystem::path& path);

}  // namespace fluxel::tiff

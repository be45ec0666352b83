#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include "core/Dataset.h"
#include "io/ReadOptions.h"
#include "io/Reader.h"

namespace fluxel {

// Knows every reader and picks one by probing the content of a source.
class ReaderRegistry {
 public:
  static const ReaderRegistry& instance();

  // The reader for `path`, or throws Error (NotFound, UnknownFormat).
  const Reader& readerFor(const std::filesystem::path& path) const;
  const std::vector<std::unique_ptr<Reader>>& readers() const { return readers_; }

 private:
  ReaderRegistry();
  std::vector<std::unique_ptr<Reader>> readers_;
};

// Opens one source: a file (its series `options.series`), a folder of single-plane files (one
// subfolder per channel), a file pattern such as "stack/z*.tif", or one file per time point named
// by a numbered range, "series/t{000..119}.tif" (zero-padded to the first number's width). Applies
// the spacing override of `options`.
Dataset openDataset(const std::filesystem::path& path, const ReadOptions& options = {});

// Opens the sources as channels of one series to be read in z slabs
// (Reader::openSlabs): one file whose reader reads planes alone, read as
// asked; anything else read whole by openChannels first (then
// SlabSeries::streamed is false). Applies the spacing override.
SlabSeries openSlabSeries(const std::vector<std::filesystem::path>& paths,
                          const ReadOptions& options = {});

// Opens a pyramid for reading brick by brick (Reader::openBricks); null
// when the source is not a pyramid its reader reads so (one level of a
// pyramid is one brick source too).
std::shared_ptr<const BrickSource> openBrickSource(const std::filesystem::path& path,
                                                   const ReadOptions& options = {});

// The series a source holds (Reader::listSeries): empty for a source of one
// image.
std::vector<SeriesInfo> listSeries(const std::filesystem::path& path,
                                   const ReadOptions& options = {});

// Opens several sources, each holding one or more channels of the same
// acquisition, and combines them as channels of one dataset.
Dataset openChannels(const std::vector<std::filesystem::path>& paths,
                     const ReadOptions& options = {});

// The files a time-point range names, "t{000..119}.tif" → t000.tif …
// t119.tif; nullopt when the name holds no such range.
std::optional<std::vector<std::filesystem::path>> timePointFiles(const std::filesystem::path& path);

// True when the last component of `path` holds a wildcard (* or ?).
bool isFilePattern(const std::filesystem::path& path);

// Files picked together (a multi-selection, a drop) that are the z planes of
// one stack: single-page TIFFs of one folder. Returns the source that reads
// exactly them, the folder itself or a pattern in it ("folder/ch0*.tif");
// nullopt when they are not single-plane TIFFs (separate channels, then).
// Throws Error when they are planes but no pattern picks out just them.
std::optional<std::filesystem::path> planeSequenceOf(
    const std::vector<std::filesystem::path>& files);

}  // namespace fluxel

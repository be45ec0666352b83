#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "core/Dataset.h"
#include "io/ReadOptions.h"
#include "io/tiff/TiffFile.h"

namespace fluxel::tiff {

// Where one z plane of one channel and frame is stored: a page (directory)
// and a sample within it.
struct PlaneRef {
  tdir_t page = 0;
  std::uint16_t sample = 0;
  std::size_t channel = 0, z = 0, frame = 0;
};

// How a TIFF file's pages make up a dataset. Each metadata dialect (ImageJ,
// OME, LSM, plain) only fills this in; one engine then reads the pixels.
struct TiffLayout {
  std::string flavour;  // reported as the reader's name, e.g. "tiff/imagej"
  Extent extent;
  std::size_t channels = 1, frames = 1;
  VoxelType type = VoxelType::UInt8;
  glm::dvec3 spacing{1.0, 1.0, 1.0};
  std::string unit;
  std::vector<ChannelInfo> channelInfo;
  std::vector<PlaneRef> planes;  // ordered by page
  // ImageJ writes stacks over 4 GiB as one page followed by raw planes; then
  // planes are read from this byte offset instead of from pages.
  std::optional<std::uint64_t> contiguousOffset;
  // What the metadata declare that the file lacks ("OME-XML declares 24
  // planes but the file has 8 pages: 16 planes are missing"); `planes` then
  // holds only the planes present. Empty for a whole file.
  std::string missing;
};

// Cuts a layout of a truncated file down to what is readable
// (ReadOptions::salvage): the planes on the first `completePages` pages (raw
// planes: those wholly inside `fileSize` bytes), then of those the leading
// complete time points, or, with less than one, the leading complete z
// planes of the first time point. Returns the note that says what was kept
// and, after "; ", `why` it was cut. Error(Truncated) when not one z plane of
// every channel is readable.
std::string salvageLayout(const TiffFile& file, TiffLayout& layout, std::size_t completePages,
                          std::uint64_t fileSize, const std::string& why);

// Reads every plane of the layout into a new dataset, after checking that the
// planes cover each (channel, z, frame) exactly once, that every page agrees
// with the layout, and that the size fits the memory budget.
Dataset readLayout(TiffFile& file, const TiffLayout& layout, const ReadOptions& options);

// The layout's channels, each named ("Channel 2" where the file names none).
std::vector<ChannelInfo> channelNames(const TiffLayout& layout);

// Checks that the planes cover each (channel, z, frame) exactly once
// (readLayout does this first).
void checkLayout(const TiffFile& file, const TiffLayout& layout);

// Checks that the layout's first page, whose size is the dataset's, claims
// no more pixels than its compressed data can hold (checkCompressedClaim);
// readLayout does this before it allocates.
void checkFirstPageClaim(TiffFile& file, const TiffLayout& layout);

// Time point `frame` of the layout as a layout of one time point, to read
// it alone; nullopt when its planes cannot be read alone (raw planes after
// one page whose time point is not one run of them).
std::optional<TiffLayout> frameLayout(const TiffLayout& layout, std::size_t frame);
// The planes [z0, z1) of time point `frame` as a layout of their own, to
// read a slab alone; nullopt as for frameLayout.
std::optional<TiffLayout> slabLayout(const TiffLayout& layout, std::size_t frame, std::size_t z0,
                                     std::size_t z1);

// Pixel spacing from the XResolution/YResolution tags, converted to µm when
// the resolution unit is inch or centimetre. Unset when the tags are absent.
struct ResolutionSpacing {
  double x = 1.0, y = 1.0;
  std::string unit;
};
std::optional<ResolutionSpacing> spacingFromResolution(float xRes, float yRes,
                                                       std::uint16_t resolutionUnit);

// "micron", "microns", "um", "\u00B5m" (as literal text), "µm" (UTF-8 or
// Latin-1) all become "µm"; other units are kept as written.
std::string normalizeUnit(std::string unit);

}  // namespace fluxel::tiff

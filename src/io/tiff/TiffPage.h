#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "core/VoxelType.h"
#include "io/tiff/TiffFile.h"

namespace fluxel::tiff {

// The fields of one TIFF directory that decide how its pixels are read.
struct PageInfo {
  std::uint32_t width = 0, height = 0;
  std::uint16_t bitsPerSample = 0;
  std::uint16_t sampleFormat = SAMPLEFORMAT_UINT;
  std::uint16_t samplesPerPixel = 1;
  std::uint16_t planarConfig = PLANARCONFIG_CONTIG;
  std::uint16_t compression = COMPRESSION_NONE;
  std::uint32_t subfileType = 0;
  bool tiled = false;
  std::string description;
  float xResolution = 0, yResolution = 0;
  std::uint16_t resolutionUnit = RESUNIT_NONE;

  bool isReducedImage() const { return (subfileType & FILETYPE_REDUCEDIMAGE) != 0; }
  std::size_t planeBytes(VoxelType type) const {
    return std::size_t{width} * height * bytesPerVoxel(type);
  }
};

// Reads the current directory's fields.
PageInfo readPageInfo(TiffFile& file);

// The voxel type of the page, or throws Unsupported naming the variant.
VoxelType pageVoxelType(const TiffFile& file, const PageInfo& page);

// Throws Error(Corrupt) naming the page when its pixels need more bytes than
// its compressed strips or tiles can hold at the codec's largest ratio
// (deflate 1032:1, LZW 3641:1, PackBits 64:1): a size changed in the header,
// refused before anything is allocated for it. Other codecs pass.
void checkCompressedClaim(const TiffFile& file, const PageInfo& page);

// Decodes the current directory into one plane per sample: destinations[s]
// receives sample s as width × height voxels, x fastest; a null destination
// skips that sample. Works for strips and tiles, interleaved and planar
// samples, and every codec libtiff has.
void readPlanes(TiffFile& file, const PageInfo& page, VoxelType type,
                std::span<std::byte* const> destinations);

}  // namespace fluxel::tiff

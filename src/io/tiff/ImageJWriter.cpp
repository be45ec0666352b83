#include "io/ImageJWriter.h"

#include <unistd.h>
#include <cstdint>
#include <cstdio>
#include <string>
#include <system_error>
#include <vector>

#include "io/AtomicFile.h"
#include "io/tiff/TiffFile.h"

namespace fluxel {

namespace {

void putU32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  // Native (little-endian) order, like the rest of the file libtiff writes;
  // readers tell the order from the "JIJI" magic.
  for (int i = 0; i < 4; ++i)
    out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}

std::string description(const Dataset& d) {
  const Extent e = d.extent();
  std::string text = "ImageJ=1.11a\n";
  text += "images=" + std::to_string(d.channelCount() * e.z * d.frameCount()) + "\n";
  if (d.channelCount() > 1)
    text += "channels=" + std::to_string(d.channelCount()) + "\n";
  text += "slices=" + std::to_string(e.z) + "\n";
  if (d.frameCount() > 1)
    text += "frames=" + std::to_string(d.frameCount()) + "\n";
  text += "hyperstack=true\n";
  if (d.channelCount() > 1)
    text += "mode=composite\n";
  const std::string unit = d.unit() == "µm" ? "micron" : d.unit();
  if (!unit.empty())
    text += "unit=" + unit + "\n";
  // ImageJ writes the z spacing as a decimal number ("2.0", never "2").
  char spacing[64];
  std::snprintf(spacing, sizeof spacing, "%.9g", d.spacing().z);
  text += "spacing=" + std::string(spacing) +
          (std::string(spacing).find_first_of(".e") == std::string::npos ? ".0" : "") + "\n";
  text += "loop=false\n";
  return text;
}

// The IJMetadata tag pair holding one LUT per channel (a ramp to its colour).
void setLuts(TIFF* tif, const Dataset& d) {
  std::vector<std::uint8_t> data{'J', 'I', 'J', 'I'};
  putU32(data, 0x6c757473);  // "luts"
  putU32(data, static_cast<std::uint32_t>(d.channelCount()));
  std::vector<std::uint32_t> counts{static_cast<std::uint32_t>(data.size())};
  const glm::vec3 fallback[] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
  for (std::size_t c = 0; c < d.channelCount(); ++c) {
    const glm::vec3 colour = d.channels()[c].color.value_or(fallback[c % 4]);
    for (int k = 0; k < 3; ++k) {
      for (int i = 0; i < 256; ++i) {
        data.push_back(static_cast<std::uint8_t>(colour[k] * static_cast<float>(i) + 0.5f));
      }
    }
    counts.push_back(768);
  }
  TIFFSetField(tif, tiff::kTagIJMetadataByteCounts, static_cast<std::uint32_t>(counts.size()),
               counts.data());
  TIFFSetField(tif, tiff::kTagIJMetadata, static_cast<std::uint32_t>(data.size()), data.data());
}

void writePages(tiff::TiffFile& file, const Dataset& d) {
  TIFF* tif = file.get();
  const Extent e = d.extent();
  const VoxelType type = d.type();
  const std::size_t planeBytes = e.x * e.y * bytesPerVoxel(type);
  const std::string text = description(d);
  for (std::size_t t = 0; t < d.frameCount(); ++t) {
    for (std::size_t z = 0; z < e.z; ++z) {
      for (std::size_t c = 0; c < d.channelCount(); ++c) {
        TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, static_cast<std::uint32_t>(e.x));
        TIFFSetField(tif, TIFFTAG_IMAGELENGTH, static_cast<std::uint32_t>(e.y));
        TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE,
                     static_cast<std::uint16_t>(8 * bytesPerVoxel(type)));
        TIFFSetField(tif, TIFFTAG_SAMPLEFORMAT,
                     static_cast<std::uint16_t>(type == VoxelType::Float32 ? SAMPLEFORMAT_IEEEFP
                                                                           : SAMPLEFORMAT_UINT));
        TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, std::uint16_t{1});
        TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, std::uint16_t{PHOTOMETRIC_MINISBLACK});
        TIFFSetField(tif, TIFFTAG_PLANARCONFIG, std::uint16_t{PLANARCONFIG_CONTIG});
        TIFFSetField(tif, TIFFTAG_COMPRESSION, std::uint16_t{COMPRESSION_NONE});
        TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, static_cast<std::uint32_t>(e.y));
        TIFFSetField(tif, TIFFTAG_XRESOLUTION, static_cast<float>(1.0 / d.spacing().x));
        TIFFSetField(tif, TIFFTAG_YRESOLUTION, static_cast<float>(1.0 / d.spacing().y));
        TIFFSetField(tif, TIFFTAG_RESOLUTIONUNIT, std::uint16_t{RESUNIT_NONE});
        if (t == 0 && z == 0 && c == 0) {
          TIFFSetField(tif, TIFFTAG_IMAGEDESCRIPTION, text.c_str());
          setLuts(tif, d);
        }
        const std::byte* plane = d.volume(c, t).bytes().data() + z * planeBytes;
        // libtiff does not modify the buffer when writing uncompressed data.
        if (TIFFWriteEncodedStrip(tif, 0, const_cast<std::byte*>(plane),
                                  static_cast<tmsize_t>(planeBytes)) < 0 ||
            TIFFWriteDirectory(tif) != 1) {
          file.fail(ErrorCode::WriteFailed, "cannot write plane " + std::to_string(z + 1));
        }
      }
    }
  }
}

}  // namespace

void writeImageJHyperstack(const Dataset& dataset, const std::filesystem::path& path) {
  if (dataset.channelCount() == 0 || dataset.frameCount() == 0) {
    throw Error(ErrorCode::InvalidArgument, path, "nothing to write: the dataset is empty");
  }
  // ImageJ reads only classic TIFF; switch to BigTIFF past its 4 GiB limit.
  const bool big = dataset.byteSize() > (std::size_t{4000} << 20);
  writeFileAtomically(path, [&](const std::filesystem::path& temp) {
    tiff::TiffFile file(temp, big ? "w8" : "w");
    writePages(file, dataset);
  });
}

}  // namespace fluxel

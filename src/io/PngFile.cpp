#include "io/PngFile.h"

#include <png.h>
#include <unistd.h>

#include <cstring>
#include <string>
#include <system_error>

#include "core/Error.h"
#include "io/AtomicFile.h"

namespace fluxel {

void writePng(const Image& image, const std::filesystem::path& path) {
  if (image.width == 0 || image.height == 0) {
    throw Error(ErrorCode::InvalidArgument, path, "cannot write an empty image");
  }
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = PNG_FORMAT_RGBA;
  writeFileAtomically(path, [&](const std::filesystem::path& temp) {
    if (!png_image_write_to_file(&png, temp.c_str(), 0, image.rgba.data(), 0, nullptr)) {
      const std::string message = png.message;
      png_image_free(&png);
      throw Error(ErrorCode::WriteFailed, path, "cannot write PNG: " + message);
    }
  });
}

Image readPng(const std::filesystem::path& path) {
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&png, path.c_str())) {
    throw Error(std::filesystem::exists(path) ? ErrorCode::Corrupt : ErrorCode::NotFound, path,
                std::string("cannot read PNG: ") + png.message);
  }
  png.format = PNG_FORMAT_RGBA;
  if (std::size_t{png.width} * png.height > (std::size_t{1} << 28)) {
    png_image_free(&png);
    throw Error(ErrorCode::TooLarge, path, "PNG dimensions are absurd");
  }
  Image image(png.width, png.height);
  if (!png_image_finish_read(&png, nullptr, image.rgba.data(), 0, nullptr)) {
    const std::string message = png.message;
    png_image_free(&png);
    throw Error(ErrorCode::Corrupt, path, "cannot decode PNG: " + message);
  }
  return image;
}

}  // namespace fluxel

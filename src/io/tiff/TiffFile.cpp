#include "io/tiff/TiffFile.h"

#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <mutex>

namespace fluxel::tiff {

namespace {

std::string format(const char* module, const char* fmt, va_list args) {
  char text[1024];
  std::vsnprintf(text, sizeof text, fmt, args);
  std::string message = text;
  if (module && *module)
    message = std::string(module) + ": " + message;
  return message;
}

TIFFExtendProc previousExtender = nullptr;

void extendWithImageJTags(TIFF* tif) {
  static const TIFFFieldInfo fields[] = {
      {kTagIJMetadataByteCounts, TIFF_VARIABLE2, TIFF_VARIABLE2, TIFF_LONG, FIELD_CUSTOM, 1, 1,
       const_cast<char*>("IJMetadataByteCounts")},
      {kTagIJMetadata, TIFF_VARIABLE2, TIFF_VARIABLE2, TIFF_BYTE, FIELD_CUSTOM, 1, 1,
       const_cast<char*>("IJMetadata")},
  };
  TIFFMergeFieldInfo(tif, fields, sizeof fields / sizeof fields[0]);
  if (previousExtender)
    previousExtender(tif);
}

}  // namespace

void registerImageJTags() {
  static std::once_flag once;
  std::call_once(once, [] { previousExtender = TIFFSetTagExtender(extendWithImageJTags); });
}

TiffFile::TiffFile(const std::filesystem::path& path, const char* mode) : path_(path) {
  registerImageJTags();
  TIFFOpenOptions* options = TIFFOpenOptionsAlloc();
  TIFFOpenOptionsSetErrorHandlerExtR(options, &TiffFile::onError, this);
  TIFFOpenOptionsSetWarningHandlerExtR(options, &TiffFile::onWarning, this);
  tif_ = TIFFOpenExt(path.c_str(), mode, options);
  TIFFOpenOptionsFree(options);
  if (!tif_) {
    const bool writing = mode[0] == 'w';
    fail(writing ? ErrorCode::WriteFailed : ErrorCode::Unreadable,
         writing ? "cannot create the TIFF file" : "not a readable TIFF file");
  }
}

TiffFile::~TiffFile() {
  if (tif_)
    TIFFClose(tif_);
}

int TiffFile::onError(TIFF*, void* self, const char* module, const char* fmt, va_list args) {
  static_cast<TiffFile*>(self)->lastMessage_ = format(module, fmt, args);
  return 1;
}

int TiffFile::onWarning(TIFF*, void*, const char*, const char*, va_list) {
  // Warnings (unknown private tags, odd but readable fields) are not errors,
  // and printing them would clutter every read of an ImageJ or LSM file.
  return 1;
}

void TiffFile::fail(ErrorCode code, const std::string& what) const {
  std::string reason = what;
  if (!lastMessage_.empty())
    reason += " (libtiff: " + lastMessage_ + ")";
  throw Error(code, path_, reason);
}

void TiffFile::setDirectory(tdir_t index) {
  const tdir_t current = TIFFCurrentDirectory(tif_);
  if (index == current)
    return;
  // Reading forward avoids walking the chain of directories from the start.
  const bool ok =
      (index == current + 1) ? TIFFReadDirectory(tif_) == 1 : TIFFSetDirectory(tif_, index) == 1;
  if (!ok)
    fail(ErrorCode::Truncated, "cannot read page " + std::to_string(index + 1));
}

tdir_t TiffFile::directoryCount() {
  if (directoryCount_ == 0) {
    const tdir_t current = TIFFCurrentDirectory(tif_);
    directoryCount_ = TIFFNumberOfDirectories(tif_);
    TIFFSetDirectory(tif_, current);
  }
  return directoryCount_;
}

std::vector<std::uint8_t> readByteTag(TIFF* tif, ttag_t tag) {
  const TIFFField* field = TIFFFieldWithTag(tif, tag);
  if (!field)
    return {};
  std::uint32_t count = 0;
  void* data = nullptr;
  if (TIFFGetField(tif, tag, &count, &data) != 1 || !data)
    return {};
  const int width = TIFFFieldSetGetSize(field);
  if (width <= 0)
    return {};
  const std::size_t bytes = static_cast<std::size_t>(count) * static_cast<std::size_t>(width);
  std::vector<std::uint8_t> out(bytes);
  std::memcpy(out.data(), data, bytes);
  return out;
}

}  // namespace fluxel::tiff

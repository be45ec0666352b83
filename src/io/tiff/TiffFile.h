#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <tiffio.h>

#include "core/Error.h"

namespace fluxel::tiff {

// An open TIFF file that turns libtiff's messages into fluxel::Error. The
// handlers are per file (TIFFOpenExt), so nothing is printed and files read on
// different threads do not mix their messages.
class TiffFile {
 public:
  // mode "r" or "w" (BigTIFF writing: "w8").
  TiffFile(const std::filesystem::path& path, const char* mode);
  ~TiffFile();
  TiffFile(const TiffFile&) = delete;
  TiffFile& operator=(const TiffFile&) = delete;

  TIFF* get() const { return tif_; }
  const std::filesystem::path& path() const { return path_; }

  // Makes directory `index` current, reading forward when it is the next one.
  void setDirectory(tdir_t index);
  tdir_t currentDirectory() const { return TIFFCurrentDirectory(tif_); }
  // Number of directories (pages), counted once and remembered.
  tdir_t directoryCount();

  // Throws an Error naming the file, with libtiff's last message appended.
  [[noreturn]] void fail(ErrorCode code, const std::string& what) const;
  const std::string& lastMessage() const { return lastMessage_; }
  void clearMessage() { lastMessage_.clear(); }

 private:
  static int onError(TIFF*, void* self, const char* module, const char* fmt, va_list args);
  static int onWarning(TIFF*, void* self, const char* module, const char* fmt, va_list args);

  std::filesystem::path path_;
  TIFF* tif_ = nullptr;
  std::string lastMessage_;
  tdir_t directoryCount_ = 0;
};

// Reads a variable-length tag (passcount, uint32 count) as raw bytes in host
// order; empty when absent.
std::vector<std::uint8_t> readByteTag(TIFF* tif, ttag_t tag);

// Registers the ImageJ private tags (IJMetadataByteCounts, IJMetadata) so they
// can be read and written with their proper types. Safe to call repeatedly.
void registerImageJTags();
inline constexpr ttag_t kTagIJMetadataByteCounts = 50838;
inline constexpr ttag_t kTagIJMetadata = 50839;
inline constexpr ttag_t kTagLsmInfo = 34412;

}  // namespace fluxel::tiff

#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace fluxel {

// A file of a binary format (CZI, LIF, ND2) read at offsets. Every read is
// checked against the file's size first, so a directory or a block that
// points past the end is an error naming the file, the offset and what was
// wanted there, never a read of garbage. Reads may run on several threads at
// once (pread).
class BinaryFile {
 public:
  // Throws Error(NotFound / Unreadable) naming the file.
  explicit BinaryFile(std::filesystem::path path);
  BinaryFile(BinaryFile&&) noexcept;
  BinaryFile& operator=(BinaryFile&&) noexcept;
  BinaryFile(const BinaryFile&) = delete;
  BinaryFile& operator=(const BinaryFile&) = delete;
  ~BinaryFile();

  const std::filesystem::path& path() const { return path_; }
  std::uint64_t size() const { return size_; }

  // Fills `out` from `offset`; Error(Truncated) when the bytes lie past the
  // end: "<what> at offset 504224 (1200 bytes) lies past the end of the file
  // (172294 bytes)".
  void read(std::uint64_t offset, std::span<std::byte> out, std::string_view what) const;
  // The same into a new buffer, after checking `count` against the file.
  std::vector<std::byte> bytes(std::uint64_t offset, std::uint64_t count,
                               std::string_view what) const;

 private:
  std::filesystem::path path_;
  int fd_ = -1;
  std::uint64_t size_ = 0;
};

// Little-endian fields of a block read from a file, in order. Reading past
// the block's end is Error(Corrupt) naming the file and `what` the block is.
class ByteReader {
 public:
  ByteReader(std::span<const std::byte> bytes, const std::filesystem::path& file,
             std::string_view what)
      : bytes_(bytes), file_(&file), what_(what) {}

  std::size_t position() const { return at_; }
  std::size_t remaining() const { return bytes_.size() - at_; }
  void seek(std::size_t at);
  void skip(std::size_t n);

  std::uint8_t u8() { return take<std::uint8_t>(); }
  std::uint16_t u16() { return take<std::uint16_t>(); }
  std::uint32_t u32() { return take<std::uint32_t>(); }
  std::uint64_t u64() { return take<std::uint64_t>(); }
  std::int32_t i32() { return take<std::int32_t>(); }
  std::int64_t i64() { return take<std::int64_t>(); }
  float f32() { return take<float>(); }
  double f64() { return take<double>(); }
  std::span<const std::byte> bytes(std::size_t n);
  // `n` bytes as text, up to the first NUL.
  std::string text(std::size_t n);
  // `n` UTF-16LE code units, as UTF-8 (surrogate pairs joined; a lone
  // surrogate becomes U+FFFD).
  std::string utf16(std::size_t n);

 private:
  template <typename T>
  T take() {
    T value;
    std::memcpy(&value, bytes(sizeof(T)).data(), sizeof(T));  // x86 and ARM are little-endian
    return value;
  }
  [[noreturn]] void overrun(std::size_t wanted) const;

  std::span<const std::byte> bytes_;
  const std::filesystem::path* file_;
  std::string what_;
  std::size_t at_ = 0;
};

// UTF-16LE bytes as UTF-8, as ByteReader::utf16 converts them.
std::string utf16ToUtf8(std::span<const std::byte> bytes);

}  // namespace fluxel

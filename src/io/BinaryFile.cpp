#include "io/BinaryFile.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <bit>
#include <cerrno>
#include <system_error>

#include "core/Error.h"

namespace fluxel {

static_assert(std::endian::native == std::endian::little, "ByteReader reads little-endian fields");

BinaryFile::BinaryFile(std::filesystem::path path) : path_(std::move(path)) {
  fd_ = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) {
    const int e = errno;
    throw Error(e == ENOENT ? ErrorCode::NotFound : ErrorCode::Unreadable, path_,
                "cannot open the file: " + std::generic_category().message(e));
  }
  struct stat st {};
  if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd_);
    fd_ = -1;
    throw Error(ErrorCode::Unreadable, path_, "is not a regular file");
  }
  size_ = static_cast<std::uint64_t>(st.st_size);
}

BinaryFile::BinaryFile(BinaryFile&& other) noexcept
    : path_(std::move(other.path_)), fd_(other.fd_), size_(other.size_) {
  other.fd_ = -1;
}

BinaryFile& BinaryFile::operator=(BinaryFile&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0)
      ::close(fd_);
    path_ = std::move(other.path_);
    fd_ = other.fd_;
    size_ = other.size_;
    other.fd_ = -1;
  }
  return *this;
}

BinaryFile::~BinaryFile() {
  if (fd_ >= 0)
    ::close(fd_);
}

void BinaryFile::read(std::uint64_t offset, std::span<std::byte> out, std::string_view what) const {
  if (offset > size_ || out.size() > size_ - offset) {
    throw Error(ErrorCode::Truncated, path_,
                std::string(what) + " at offset " + std::to_string(offset) + " (" +
                    std::to_string(out.size()) + " bytes) lies past the end of the file (" +
                    std::to_string(size_) + " bytes)");
  }
  std::size_t done = 0;
  while (done < out.size()) {
    const ssize_t n =
        ::pread(fd_, out.data() + done, out.size() - done, static_cast<off_t>(offset + done));
    if (n < 0 && errno == EINTR)
      continue;
    if (n <= 0) {
      throw Error(ErrorCode::Unreadable, path_,
                  "reading " + std::string(what) + " at offset " + std::to_string(offset) +
                      " failed" + (n < 0 ? ": " + std::generic_category().message(errno) : ""));
    }
    done += static_cast<std::size_t>(n);
  }
}

std::vector<std::byte> BinaryFile::bytes(std::uint64_t offset, std::uint64_t count,
                                         std::string_view what) const {
  if (offset > size_ || count > size_ - offset) {
    throw Error(ErrorCode::Truncated, path_,
                std::string(what) + " at offset " + std::to_string(offset) + " (" +
                    std::to_string(count) + " bytes) lies past the end of the file (" +
                    std::to_string(size_) + " bytes)");
  }
  std::vector<std::byte> out(static_cast<std::size_t>(count));
  read(offset, out, what);
  return out;
}

void ByteReader::overrun(std::size_t wanted) const {
  throw Error(ErrorCode::Corrupt, *file_,
              what_ + " ends early: " + std::to_string(wanted) + " bytes wanted at byte " +
                  std::to_string(at_) + " of " + std::to_string(bytes_.size()));
}

void ByteReader::seek(std::size_t at) {
  if (at > bytes_.size())
    overrun(at - at_);
  at_ = at;
}

void ByteReader::skip(std::size_t n) {
  (void)bytes(n);
}

std::span<const std::byte> ByteReader::bytes(std::size_t n) {
  if (n > bytes_.size() - at_)
    overrun(n);
  const auto out = bytes_.subspan(at_, n);
  at_ += n;
  return out;
}

std::string ByteReader::text(std::size_t n) {
  const auto b = bytes(n);
  std::string s(reinterpret_cast<const char*>(b.data()), b.size());
  s.resize(std::min(s.size(), s.find('\0')));
  return s;
}

std::string ByteReader::utf16(std::size_t n) {
  if (n > remaining() / 2)
    overrun(n * 2);
  return utf16ToUtf8(bytes(n * 2));
}

std::string utf16ToUtf8(std::span<const std::byte> bytes) {
  std::string out;
  out.reserve(bytes.size() / 2);
  const auto unit = [&](std::size_t i) {
    return static_cast<std::uint32_t>(std::to_integer<unsigned>(bytes[2 * i]) |
                                      (std::to_integer<unsigned>(bytes[2 * i + 1]) << 8));
  };
  const std::size_t n = bytes.size() / 2;
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t c = unit(i);
    if (c >= 0xD800 && c <= 0xDBFF && i + 1 < n && unit(i + 1) >= 0xDC00 && unit(i + 1) <= 0xDFFF) {
      c = 0x10000 + ((c - 0xD800) << 10) + (unit(i + 1) - 0xDC00);
      ++i;
    } else if (c >= 0xD800 && c <= 0xDFFF) {
      c = 0xFFFD;
    }
    if (c < 0x80) {
      out += static_cast<char>(c);
    } else if (c < 0x800) {
      out += static_cast<char>(0xC0 | (c >> 6));
      out += static_cast<char>(0x80 | (c & 0x3F));
    } else if (c < 0x10000) {
      out += static_cast<char>(0xE0 | (c >> 12));
      out += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (c & 0x3F));
    } else {
      out += static_cast<char>(0xF0 | (c >> 18));
      out += static_cast<char>(0x80 | ((c >> 12) & 0x3F));
      out += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (c & 0x3F));
    }
  }
  return out;
}

}  // namespace fluxel

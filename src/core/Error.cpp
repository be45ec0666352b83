#include "core/Error.h"

namespace fluxel {

namespace {

// Messages quote what files hold (names, keys, a parser's last token); a
// damaged file's bytes are not always UTF-8. Each byte that does not begin a
// valid sequence becomes U+FFFD, so a message always prints and parses.
std::string validUtf8(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  const auto* s = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  for (std::size_t i = 0; i < n;) {
    const unsigned char c = s[i];
    std::size_t length = 0;
    unsigned min = 0;
    if (c < 0x80) {
      out += static_cast<char>(c);
      ++i;
      continue;
    }
    if (c >= 0xC2 && c <= 0xDF) {
      length = 2;
      min = 0x80;
    } else if (c >= 0xE0 && c <= 0xEF) {
      length = 3;
      min = 0x800;
    } else if (c >= 0xF0 && c <= 0xF4) {
      length = 4;
      min = 0x10000;
    }
    bool valid = length > 0 && i + length <= n;
    unsigned code = length == 2 ? c & 0x1Fu : length == 3 ? c & 0x0Fu : c & 0x07u;
    for (std::size_t k = 1; valid && k < length; ++k) {
      valid = (s[i + k] & 0xC0) == 0x80;
      code = (code << 6) | (s[i + k] & 0x3Fu);
    }
    valid = valid && code >= min && code <= 0x10FFFF && !(code >= 0xD800 && code <= 0xDFFF);
    if (valid) {
      out.append(text, i, length);
      i += length;
    } else {
      out += "\xEF\xBF\xBD";
      ++i;
    }
  }
  return out;
}

}  // namespace

std::string_view toString(ErrorCode code) {
  switch (code) {
    case ErrorCode::NotFound:
      return "not found";
    case ErrorCode::Unreadable:
      return "unreadable";
    case ErrorCode::UnknownFormat:
      return "unknown format";
    case ErrorCode::Unsupported:
      return "unsupported";
    case ErrorCode::Truncated:
      return "truncated";
    case ErrorCode::Inconsistent:
      return "inconsistent";
    case ErrorCode::TooLarge:
      return "too large";
    case ErrorCode::Corrupt:
      return "corrupt";
    case ErrorCode::InvalidArgument:
      return "invalid argument";
    case ErrorCode::WriteFailed:
      return "write failed";
    case ErrorCode::Cancelled:
      return "cancelled";
  }
  return "error";
}

Error::Error(ErrorCode code, const std::filesystem::path& path, const std::string& reason)
    : std::runtime_error(validUtf8(path.string() + ": " + reason)),
      code_(code),
      path_(path),
      reason_(validUtf8(reason)) {}

Error::Error(ErrorCode code, const std::string& reason)
    : std::runtime_error(validUtf8(reason)), code_(code), reason_(validUtf8(reason)) {}

}  // namespace fluxel

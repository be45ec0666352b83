#include "core/Error.h"

namespace fluxel {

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
    : std::runtime_error(path.string() + ": " + reason),
      code_(code),
      path_(path),
      reason_(reason) {}

Error::Error(ErrorCode code, const std::string& reason)
    : std::runtime_error(reason), code_(code), reason_(reason) {}

}  // namespace fluxel

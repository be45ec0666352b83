#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace fluxel {

// What went wrong, so callers (and tests) can react to the kind of failure
// rather than to the wording of a message.
enum class ErrorCode {
  NotFound,         // the file or folder does not exist
  Unreadable,       // it exists but cannot be opened or read
  UnknownFormat,    // no reader recognises the content
  Unsupported,      // a recognised format in a variant we do not read
  Truncated,        // the file ends before the data it declares
  Inconsistent,     // the metadata contradicts itself or the data
  TooLarge,         // the declared size overflows or exceeds the memory budget
  Corrupt,          // the decoder reported damaged data
  InvalidArgument,  // a caller passed a bad value (option, size, path)
  WriteFailed,      // writing an output file failed
  Cancelled,        // the user stopped a long computation before it finished
};

std::string_view toString(ErrorCode code);

// The one exception type of the project. Its message always names the file
// (when there is one) and says the problem in words a user understands.
class Error : public std::runtime_error {
 public:
  Error(ErrorCode code, const std::filesystem::path& path, const std::string& reason);
  Error(ErrorCode code, const std::string& reason);

  ErrorCode code() const { return code_; }
  const std::filesystem::path& path() const { return path_; }
  const std::string& reason() const { return reason_; }

 private:
  ErrorCode code_;
  std::filesystem::path path_;
  std::string reason_;
};

}  // namespace fluxel

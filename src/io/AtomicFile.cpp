#include "io/AtomicFile.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>

#include "core/Error.h"

namespace fluxel {

namespace {

// Flushes a file (or, for a folder, the rename in it) to the disk.
void syncPath(const std::filesystem::path& path, bool directory) {
  const int fd = ::open(path.c_str(), directory ? O_RDONLY | O_DIRECTORY : O_RDONLY);
  if (fd < 0)
    return;  // best effort: the data were written, only durability is at stake
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

void writeFileAtomically(const std::filesystem::path& target,
                         const std::function<void(const std::filesystem::path& temp)>& write) {
  const std::filesystem::path temp =
      target.string() + ".tmp-" + std::to_string(static_cast<long>(::getpid()));
  try {
    write(temp);
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(temp, ignored);
    throw;
  }
  syncPath(temp, false);
  std::error_code ec;
  std::filesystem::rename(temp, target, ec);
  if (ec) {
    std::filesystem::remove(temp, ec);
    throw Error(ErrorCode::WriteFailed, target, "cannot move the finished file into place");
  }
  const std::filesystem::path folder = target.parent_path();
  syncPath(folder.empty() ? std::filesystem::path(".") : folder, true);
}

void writeTextFileAtomically(const std::filesystem::path& target, std::string_view text) {
  writeFileAtomically(target, [&](const std::filesystem::path& temp) {
    const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) {
      throw Error(ErrorCode::WriteFailed, target,
                  std::string("cannot create a file beside it: ") + std::strerror(errno));
    }
    std::size_t done = 0;
    while (done < text.size()) {
      const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
      if (n < 0 && errno == EINTR)
        continue;
      if (n <= 0) {
        const int error = errno;
        ::close(fd);
        throw Error(ErrorCode::WriteFailed, target,
                    std::string("cannot write: ") + std::strerror(error));
      }
      done += static_cast<std::size_t>(n);
    }
    if (::close(fd) != 0) {
      throw Error(ErrorCode::WriteFailed, target,
                  std::string("cannot finish writing: ") + std::strerror(errno));
    }
  });
}

std::string readTextFile(const std::filesystem::path& file, std::size_t maxBytes,
                         const std::string& what) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec))
    throw Error(ErrorCode::NotFound, file, "no such " + what);
  const auto size = std::filesystem::file_size(file, ec);
  if (ec)
    throw Error(ErrorCode::Unreadable, file, "cannot read the " + what);
  if (size > maxBytes)
    throw Error(ErrorCode::TooLarge, file, "too large for a " + what);
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in && !in.eof())
    throw Error(ErrorCode::Unreadable, file, "cannot read the " + what);
  return text.str();
}

}  // namespace fluxel

#include "fuzz/FuzzSupport.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <system_error>

#include "core/Dataset.h"
#include "core/Error.h"
#include "io/MemoryBudget.h"
#include "io/ReaderRegistry.h"

namespace fluxel::fuzz {

namespace {

std::filesystem::path& scratchPath() {
  static std::filesystem::path path;
  return path;
}

void clearScratch() {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(scratch(), ec))
    std::filesystem::remove_all(entry.path(), ec);
}

void removeScratch() {
  std::error_code ec;
  std::filesystem::remove_all(scratchPath(), ec);
  std::filesystem::remove_all(scratchPath().string() + "-data", ec);
}

}  // namespace

void initialize() {
  setDefaultMemoryLimit(kMemoryLimit);
  const char* base = std::getenv("FLUXEL_FUZZ_SCRATCH");
  std::filesystem::path root = base ? base : std::filesystem::temp_directory_path();
  scratchPath() = root / ("fluxel-fuzz-" + std::to_string(::getpid()));
  std::filesystem::create_directories(scratchPath());
  std::atexit(removeScratch);  // a crash leaves it, beside its finding
}

const std::filesystem::path& scratch() {
  return scratchPath();
}

std::filesystem::path writeInput(const std::uint8_t* data, std::size_t size,
                                 const std::string& name) {
  clearScratch();
  const std::filesystem::path path = scratch() / name;
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", path.c_str());
    std::abort();
  }
  return path;
}

std::filesystem::path writeParts(const std::uint8_t* data, std::size_t size,
                                 const std::string& root) {
  clearScratch();
  const std::filesystem::path folder = scratch() / root;
  std::filesystem::create_directories(folder);
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  std::size_t begin = 0;
  while (begin <= input.size()) {
    std::size_t end = input.find(kPartSeparator, begin);
    if (end == std::string_view::npos)
      end = input.size();
    const std::string_view part = input.substr(begin, end - begin);
    begin = end + kPartSeparator.size();
    const std::size_t newline = part.find('\n');
    if (newline == std::string_view::npos || newline == 0)
      continue;
    const std::filesystem::path name(std::string(part.substr(0, newline)));
    bool inside = !name.is_absolute() && !name.has_root_name();
    for (const auto& component : name)
      inside = inside && component != ".." && component != "." && !component.empty();
    if (!inside)
      continue;
    const std::filesystem::path path = folder / name;
    std::error_code ec;
    std::filesystem::create_directories(path.parent_path(), ec);
    if (ec || std::filesystem::is_directory(path, ec))
      continue;
    std::ofstream out(path, std::ios::binary);
    const std::string_view content = part.substr(newline + 1);
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
  }
  return folder;
}

void readEveryFrame(const std::filesystem::path& path, ReadOptions options) {
  options.streamFrames = true;
  options.frameBudget = std::size_t{8} << 20;
  Dataset data = openDataset(path, options);
  for (std::size_t f = 0; f < data.frameCount(); ++f)
    data.showFrame(f);
}

void require(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "fuzz: %s\n", what);
    std::abort();
  }
}

void expectOnlyErrors(const std::function<void()>& body, const std::filesystem::path& file) {
  try {
    body();
  } catch (const Error& e) {
    // The outcome hostile input should have: a message naming the problem,
    // and the file.
    const std::string message = e.what();
    if (!file.empty() && e.path().empty() &&
        message.find(file.filename().string()) == std::string::npos) {
      std::fprintf(stderr, "fuzz: an error that does not name %s: %s\n", file.c_str(),
                   message.c_str());
      std::abort();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: an exception other than fluxel::Error escaped: %s\n", e.what());
    std::abort();
  }
}

}  // namespace fluxel::fuzz

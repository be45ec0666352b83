#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <span>
#include <string_view>

#include "core/Dataset.h"
#include "io/ReadOptions.h"

namespace fluxel {

// What a reader is shown to decide whether it can read a source: the path,
// whether it is a folder, and the first bytes of a file.
struct ProbeInput {
  std::filesystem::path path;
  bool isDirectory = false;
  std::span<const std::byte> head;  // up to 512 bytes; empty for folders
};

// One file format. Readers are stateless; the registry owns one of each.
class Reader {
 public:
  virtual ~Reader() = default;
  virtual std::string_view name() const = 0;
  // True when this reader recognises the content (not only the extension).
  virtual bool probe(const ProbeInput& input) const = 0;
  // Reads the whole dataset, or throws fluxel::Error naming the file.
  virtual Dataset read(const std::filesystem::path& path, const ReadOptions& options) const = 0;
  // Opens a time series streamed (Dataset::streamed): its header now, its
  // time points as they are shown, with `budget` bytes for them. Nullopt
  // when the file holds one time point or this reader cannot read one
  // alone (then read() reads the whole).
  virtual std::optional<Dataset> openStreamed(const std::filesystem::path& path,
                                              const ReadOptions& options,
                                              std::size_t budget) const {
    (void)path;
    (void)options;
    (void)budget;
    return std::nullopt;
  }
};

}  // namespace fluxel

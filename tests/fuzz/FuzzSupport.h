#pragma once

// What the fuzz targets share: the input written where a reader can open
// it, a memory limit that keeps a hostile claim from sizing a giant buffer,
// and the rule that the only acceptable failure is an Error.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

#include "io/ReadOptions.h"

namespace fluxel::fuzz {

// The memory one read may take in a fuzz run (MemoryBudget); libFuzzer's
// own limit (-rss_limit_mb, -malloc_limit_mb) is set above it by ./dev fuzz.
constexpr std::size_t kMemoryLimit = std::size_t{256} << 20;

// Called once per process: the memory limit, and a scratch folder of this
// process's own (several fuzz jobs run side by side).
void initialize();

// The scratch folder, emptied before each input.
const std::filesystem::path& scratch();

// Writes the input as scratch()/name and returns the path.
std::filesystem::path writeInput(const std::uint8_t* data, std::size_t size,
                                 const std::string& name);

// Writes an input holding several files, each part "relative/path\n" then
// its content, parts separated by kPartSeparator, under scratch()/root;
// returns that folder. Names that would leave it ("..", absolute) are
// dropped, so a mutated name never reaches another file.
inline constexpr std::string_view kPartSeparator = "\n=====\n";
std::filesystem::path writeParts(const std::uint8_t* data, std::size_t size,
                                 const std::string& root);

// Opens `path` as a user would see all of it: streamed, every time point
// shown in turn, within a small frame budget. `options` chooses the series,
// level and salvage.
void readEveryFrame(const std::filesystem::path& path, ReadOptions options);

// Aborts with `what` unless `ok`: a property of what was read that failed.
void require(bool ok, const char* what);

// Runs `body`: a fluxel::Error is the expected outcome of hostile input,
// and it must name `file` (Error::path() or the message) when one is given.
// Anything else escaping (another exception, an Error naming nothing) is a
// finding and aborts.
void expectOnlyErrors(const std::function<void()>& body, const std::filesystem::path& file = {});

}  // namespace fluxel::fuzz

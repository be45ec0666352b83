// Fuzz target for one image format: the input is a file of that format
// (FLUXEL_FUZZ_FILE names it, so that the content, not the name, decides the
// reader). It is listed, opened, opened again with salvage, and every time
// point of a streamed series is read. Only an Error naming the file may come
// out.
#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "core/Dataset.h"
#include "fuzz/FuzzSupport.h"
#include "io/ReaderRegistry.h"

#ifndef FLUXEL_FUZZ_FILE
#error "FLUXEL_FUZZ_FILE names the input file (\"input.tif\")"
#endif

namespace {

void readAll(const std::filesystem::path& path, bool salvage, std::size_t series) {
  fluxel::ReadOptions options;
  options.salvage = salvage;
  options.series = series;
  fluxel::fuzz::readEveryFrame(path, options);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fluxel::fuzz::initialize();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path path = fluxel::fuzz::writeInput(data, size, FLUXEL_FUZZ_FILE);
  using fluxel::fuzz::expectOnlyErrors;
  std::size_t series = 1;
  expectOnlyErrors([&] { series = std::max<std::size_t>(fluxel::listSeries(path).size(), 1); },
                   path);
  // The first series plainly, and with salvage; a few more, as a user
  // choosing among them would.
  expectOnlyErrors([&] { readAll(path, false, 0); }, path);
  expectOnlyErrors([&] { readAll(path, true, 0); }, path);
  for (std::size_t s = 1; s < std::min<std::size_t>(series, 4); ++s)
    expectOnlyErrors([&] { readAll(path, false, s); }, path);
  return 0;
}

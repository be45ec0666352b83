// Fuzz target for a source made of several files: an OME-Zarr store, a
// folder of z planes, a detached NRRD header and its data. The input holds
// the files (FuzzSupport.h, writeParts) under FLUXEL_FUZZ_ROOT, and
// FLUXEL_FUZZ_OPEN, relative to it, is what is opened. Only an Error may
// come out.
#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "core/Dataset.h"
#include "fuzz/FuzzSupport.h"
#include "io/ReaderRegistry.h"

#if !defined(FLUXEL_FUZZ_ROOT) || !defined(FLUXEL_FUZZ_OPEN)
#error "FLUXEL_FUZZ_ROOT and FLUXEL_FUZZ_OPEN name the folder written and the source opened"
#endif

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fluxel::fuzz::initialize();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path root = fluxel::fuzz::writeParts(data, size, FLUXEL_FUZZ_ROOT);
  const std::filesystem::path path = (root / FLUXEL_FUZZ_OPEN).lexically_normal();
  using fluxel::fuzz::expectOnlyErrors;
  std::size_t series = 1;
  expectOnlyErrors([&] { series = std::max<std::size_t>(fluxel::listSeries(path).size(), 1); });
  for (std::size_t s = 0; s < std::min<std::size_t>(series, 3); ++s) {
    for (std::size_t level = 0; level < 2; ++level) {
      expectOnlyErrors([&] {
        fluxel::ReadOptions options;
        options.series = s;
        options.level = level;
        fluxel::fuzz::readEveryFrame(path, options);
      });
    }
  }
  return 0;
}

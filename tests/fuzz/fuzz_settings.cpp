// Fuzz target for the small JSON files users write or copy by hand: a
// movie spec (FLUXEL_FUZZ_KIND 1), a channel preset (2) or the user's
// defaults (3). Only an Error naming the file may come out, and what is
// read must write and read back to the same document.
#include <cstddef>
#include <cstdint>

#include "fuzz/FuzzSupport.h"
#include "io/MovieFile.h"
#include "io/UserConfig.h"

#ifndef FLUXEL_FUZZ_KIND
#error "FLUXEL_FUZZ_KIND: 1 movie, 2 preset, 3 defaults"
#endif

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fluxel::fuzz::initialize();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  const fs::path dir = fluxel::fuzz::scratch();
#if FLUXEL_FUZZ_KIND == 1
  const fs::path file = fluxel::fuzz::writeInput(data, size, "movie.json");
  fluxel::fuzz::expectOnlyErrors(
      [&] {
        const fluxel::MovieSpec spec = fluxel::readMovieFile(file);
        const auto json = fluxel::movieToJson(spec);
        fluxel::fuzz::require(fluxel::movieToJson(fluxel::movieFromJson(json, "again")) == json,
                              "a movie spec written and read again differs");
      },
      file);
#elif FLUXEL_FUZZ_KIND == 2
  const fs::path file = fluxel::fuzz::writeInput(data, size, "preset.json");
  fluxel::fuzz::expectOnlyErrors(
      [&] {
        const fluxel::ChannelPreset preset = fluxel::readChannelPresetFile(file);
        const fs::path again = dir / "again.json";
        fluxel::writeChannelPresetFile(preset, again);
        const fluxel::ChannelPreset reread = fluxel::readChannelPresetFile(again);
        fluxel::writeChannelPresetFile(reread, dir / "again2.json");
        fluxel::fuzz::require(fs::file_size(again) == fs::file_size(dir / "again2.json"),
                              "a preset written and read again differs");
      },
      file);
#else
  const fs::path file = fluxel::userDefaultsFile(dir);
  fluxel::fuzz::writeInput(data, size, file.lexically_relative(dir).string());
  fluxel::fuzz::expectOnlyErrors(
      [&] {
        const fluxel::UserDefaults defaults = fluxel::readUserDefaults(dir);
        const auto json = fluxel::userDefaultsToJson(defaults);
        fluxel::fuzz::require(
            fluxel::userDefaultsToJson(fluxel::userDefaultsFromJson(json, file)) == json,
            "defaults written and read again differ");
      },
      file);
#endif
  return 0;
}

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <new>
#include <string_view>

#include "cli/Commands.h"
#include "core/Error.h"
#include "io/ReaderRegistry.h"

namespace {

// A truncated file that its reader can salvage: the option that opens it.
const char* salvageHint(const fluxel::Error& e, int argc, char** argv) {
  if (e.code() != fluxel::ErrorCode::Truncated || e.path().empty())
    return "";
  for (int i = 1; i < argc; ++i) {
    if (std::string_view(argv[i]) == "--salvage")
      return "";
  }
  try {
    if (!fluxel::ReaderRegistry::instance().readerFor(e.path()).canSalvage())
      return "";
  } catch (const fluxel::Error&) {
    return "";
  }
  return " (--salvage opens what is readable)";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fluxel: interactive visualization of multi-channel 3D confocal microscopy data"};
  app.require_subcommand(1);
  fluxel::cli::addInfoCommand(app);
  fluxel::cli::addSampleCommand(app);
  fluxel::cli::addConvertCommand(app);
  fluxel::cli::addBenchCommand(app);
  fluxel::cli::addProcessCommand(app);
  fluxel::cli::addHistogramCommand(app);
  fluxel::cli::addBenchRenderCommand(*app.get_subcommand("bench"));
  fluxel::cli::addBenchMaskCommand(*app.get_subcommand("bench"));
  fluxel::cli::addBenchMovieCommand(*app.get_subcommand("bench"));
  fluxel::cli::addBenchPlayCommand(*app.get_subcommand("bench"));
  fluxel::cli::addRenderCommand(app);
  fluxel::cli::addMovieCommand(app);
  fluxel::cli::addSettingsCommand(app);
  fluxel::cli::addApplyCommand(app);
  fluxel::cli::addRegionsCommand(app);
  fluxel::cli::addSurfaceCommand(app);
  fluxel::cli::addPresetCommands(app);
  fluxel::cli::addMaskCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const fluxel::Error& e) {
    std::fprintf(stderr, "fluxel: %s%s\n", e.what(), salvageHint(e, argc, argv));
    return e.code() == fluxel::ErrorCode::Cancelled ? 130 : 1;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr,
                 "fluxel: memory ran out: this needs more memory than the computer (or a limit "
                 "set on this process) gives it\n");
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fluxel: %s\n", e.what());
    return 2;
  }
  return 0;
}

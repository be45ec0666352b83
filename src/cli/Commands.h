#pragma once

#include <array>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

// Each sub-command registers its options on the app and returns the action to
// run when it was chosen.
namespace fluxel::cli {

void addInfoCommand(CLI::App& app);
void addSampleCommand(CLI::App& app);
void addConvertCommand(CLI::App& app);
void addBenchCommand(CLI::App& app);
void addProcessCommand(CLI::App& app);
void addHistogramCommand(CLI::App& app);
void addRenderCommand(CLI::App& app);
void addMovieCommand(CLI::App& app);
// Adds `movie` under the `bench` sub-command.
void addBenchMovieCommand(CLI::App& bench);
void addBenchPlayCommand(CLI::App& bench);
void addSettingsCommand(CLI::App& app);
void addApplyCommand(CLI::App& app);
void addRegionsCommand(CLI::App& app);
void addSurfaceCommand(CLI::App& app);
// `preset` and `defaults`.
void addPresetCommands(CLI::App& app);
// Adds `render` under the `bench` sub-command.
void addBenchRenderCommand(CLI::App& bench);
void addMaskCommand(CLI::App& app);
// Adds `mask` under the `bench` sub-command.
void addBenchMaskCommand(CLI::App& bench);

// --memory-limit SIZE ("4G", "512M"): the most memory the command's file
// reads may take (io/MemoryBudget.h, setDefaultMemoryLimit), in place of
// the memory available; set as the option is parsed.
void addMemoryLimitOption(CLI::App& cmd);
// --gpu-memory SIZE: the GL renderer's budget for volume textures.
void addGpuMemoryOption(CLI::App& cmd);

// The median of the values (0 for none): the benchmarks' summary.
double medianOf(std::vector<double> values);

// Parses "X,Y,Z" into three numbers; throws CLI::ValidationError otherwise.
std::array<double, 3> parseTriple(const std::string& text, const std::string& what);

}  // namespace fluxel::cli

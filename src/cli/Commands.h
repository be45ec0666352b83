#pragma once

#include <array>
#include <string>

#include <CLI/CLI.hpp>

// Each sub-command registers its options on the app and returns the action to
// run when it was chosen.
namespace fluxel::cli {

void addInfoCommand(CLI::App& app);
void addSampleCommand(CLI::App& app);
void addBenchCommand(CLI::App& app);

// Parses "X,Y,Z" into three numbers; throws CLI::ValidationError otherwise.
std::array<double, 3> parseTriple(const std::string& text, const std::string& what);

}  // namespace fluxel::cli

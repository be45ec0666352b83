#pragma once

#include <filesystem>
#include <string>

namespace fluxel::test {

// ../shared/data beside the checkout: the real microscopy files.
std::filesystem::path sharedData();
std::filesystem::path sourceDir();
// A fresh, empty folder for one test's files, under the build tree.
std::filesystem::path scratchDir(const std::string& name);
// The fluxel command-line binary built with the tests.
std::filesystem::path fluxelBinary();
// Debian's python3, which has numpy and tifffile.
std::string python();

// Runs a shell command; returns its exit status and fills `output` with its
// standard output and error.
int runCommand(const std::string& command, std::string* output = nullptr);
std::string shellQuote(const std::string& text);

}  // namespace fluxel::test

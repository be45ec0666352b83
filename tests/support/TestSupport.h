#pragma once

#include <filesystem>
#include <functional>
#include <string>

#include "core/Image.h"
#include "core/Mesh.h"

namespace fluxel::test {

// Mean of the R, G and B values of every pixel, 0 to 255.
double meanBrightness(const Image& image);
// The share of pixels with R, G or B above 10 of 255 (on a black
// background: what shows), as bench/compare_frames.py counts it.
double coverage(const Image& image);

// Volume enclosed by a closed mesh (divergence theorem); positive when its
// triangles are counter-clockwise seen from outside.
double signedVolume(const TriangleMesh& mesh);

// ../shared/data beside the checkout: the real microscopy files.
std::filesystem::path sharedData();
std::filesystem::path sourceDir();
// A fresh, empty folder for one test's files, under the build tree.
std::filesystem::path scratchDir(const std::string& name);
// A user configuration folder that stays empty (for XDG_CONFIG_HOME), so
// that no one's saved defaults change what the tests see.
std::filesystem::path emptyConfigDir();
// A folder of generated input files shared by the tests of one suite. CTest
// runs every test in its own process, several at once, so the folder is made
// once: `generate(dir)` fills a private folder that is then renamed into
// place; a process that loses the race uses the winner's. `key` names the
// content (e.g. the generating script's text), so a changed generator makes a
// new folder. Returns the folder; failures are reported through gtest.
std::filesystem::path sharedFixture(
    const std::string& name, const std::string& key,
    const std::function<bool(const std::filesystem::path&)>& generate);
// A shared fixture made by a Python script of the source tree, run with
// Debian's python3 as `script OUTDIR`; remade when the script changes.
std::filesystem::path pythonFixture(const std::string& name, const std::string& script);
// A file's whole content (empty when it cannot be read), and a file
// written with exactly `text`.
std::string readText(const std::filesystem::path& file);
void writeText(const std::filesystem::path& file, const std::string& text);
// The text of a file of the source tree (for fixture keys).
std::string sourceText(const std::string& relativePath);

// The fluxel command-line binary built with the tests.
std::filesystem::path fluxelBinary();
// Debian's python3, which has numpy and tifffile.
std::string python();

// Runs a shell command; returns its exit status and fills `output` with its
// standard output and error.
int runCommand(const std::string& command, std::string* output = nullptr);
std::string shellQuote(const std::string& text);

// Runs the fluxel binary with `args` (already quoted) as a user without a
// display would, with `config` as the settings folder (XDG_CONFIG_HOME);
// returns the exit status, the output in `output`.
int runFluxel(const std::string& args, const std::filesystem::path& config,
              std::string* output = nullptr);

}  // namespace fluxel::test

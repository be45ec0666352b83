#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include "cli/Commands.h"
#include "io/ImageJWriter.h"
#include "process/SampleGenerator.h"

namespace fluxel::cli {

namespace {

struct SampleCliOptions {
  std::string output;
  std::string size = "512,512,160";
  std::size_t channels = 3;
  std::uint64_t seed = 1;
};

void run(const SampleCliOptions& o) {
  const auto size = parseTriple(o.size, "--size");
  SampleOptions options;
  for (double v : size) {
    if (v < 1 || v > 65536 || v != static_cast<double>(static_cast<std::size_t>(v))) {
      throw CLI::ValidationError("--size", "each size must be a whole number from 1 to 65536");
    }
  }
  options.size = {static_cast<std::size_t>(size[0]), static_cast<std::size_t>(size[1]),
                  static_cast<std::size_t>(size[2])};
  options.channels = o.channels;
  options.seed = o.seed;
  const auto start = std::chrono::steady_clock::now();
  const Dataset sample = generateSample(options);
  writeImageJHyperstack(sample, o.output);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("wrote %s: %zu × %zu × %zu × %zu channels, %s, in %.2f s\n", o.output.c_str(),
              options.size.x, options.size.y, options.size.z, options.channels,
              std::string(toString(sample.type())).c_str(), seconds);
}

}  // namespace

void addSampleCommand(CLI::App& app) {
  auto options = std::make_shared<SampleCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "sample", "Write the procedural sample dataset (fibres, nuclei, muscle) as an ImageJ TIFF");
  cmd->add_option("output", options->output, "Output .tif file")->required();
  cmd->add_option("--size", options->size, "Size in voxels: X,Y,Z")->capture_default_str();
  cmd->add_option("--channels", options->channels, "Number of channels (1-4)")
      ->check(CLI::Range(1, 4))
      ->capture_default_str();
  cmd->add_option("--seed", options->seed, "Random seed")->capture_default_str();
  cmd->callback([options] { run(*options); });
}

}  // namespace fluxel::cli

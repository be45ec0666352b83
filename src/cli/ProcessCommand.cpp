#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "cli/Commands.h"
#include "core/Error.h"
#include "io/ImageJWriter.h"
#include "io/ReaderRegistry.h"
#include "process/MedianFilter.h"

namespace fluxel::cli {

namespace {

struct ProcessCliOptions {
  std::string input;
  std::string output;
  std::size_t median = 0;  // window size in x and y: 3 or 5
  std::optional<std::size_t> zRadius;
  std::optional<std::size_t> channel;
  unsigned threads = 0;
};

void runProcess(const ProcessCliOptions& o) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::equivalent(o.input, o.output, ec)) {
    // The result replaces nothing the user has; write it beside the input.
    throw Error(ErrorCode::InvalidArgument, o.output,
                "is the input file: give another output path");
  }
  const auto start = std::chrono::steady_clock::now();
  const Dataset input = openDataset(o.input);
  MedianOptions median;
  median.radius = o.median / 2;
  median.zRadius = o.zRadius;
  median.threads = o.threads;
  const Dataset output = medianFilter(input, median, o.channel);
  writeImageJHyperstack(output, o.output);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const std::size_t rz = o.zRadius.value_or(median.radius);
  std::printf("wrote %s: median %zu×%zu×%zu of %s, in %.2f s\n", o.output.c_str(), o.median,
              o.median, 2 * rz + 1,
              o.channel ? ("channel " + std::to_string(*o.channel)).c_str() : "all channels",
              seconds);
}

}  // namespace

void addProcessCommand(CLI::App& app) {
  auto options = std::make_shared<ProcessCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "process", "Pre-process a dataset (median denoise) and write it as an ImageJ TIFF");
  cmd->add_option("input", options->input, "Volume file, folder or pattern (as for info)")
      ->required();
  cmd->add_option("-o,--output", options->output, "Output .tif file")->required();
  cmd->add_option("--median", options->median, "Median filter of N×N×N voxels (3 or 5)")
      ->check(CLI::IsMember({3, 5}))
      ->required();
  cmd->add_option("--z-radius", options->zRadius,
                  "Median reach along z in voxels (0-2; default: the xy radius), for stacks "
                  "whose z spacing is coarser than xy")
      ->check(CLI::Range(0, 2));
  cmd->add_option("--channel", options->channel,
                  "Filter only this channel (from 0); the others are copied");
  cmd->add_option("--threads", options->threads, "Threads (0 = all cores)")->capture_default_str();
  cmd->callback([options] { runProcess(*options); });
}

}  // namespace fluxel::cli

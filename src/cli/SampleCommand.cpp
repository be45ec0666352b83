#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "cli/Commands.h"
#include "cli/PyramidOutput.h"
#include "core/Parallel.h"
#include "io/ImageJWriter.h"
#include "io/NrrdWriter.h"
#include "process/SampleGenerator.h"

namespace fluxel::cli {

namespace {

struct SampleCliOptions {
  std::string output;
  std::string size = "512,512,160";
  std::size_t channels = 3;
  std::uint64_t seed = 1;
  int bits = 8;
  std::string zarr;  // an OME-Zarr pyramid, written slab by slab
  PyramidCliOptions pyramid;
};

// An 8-bit volume of the sample as 16 bits: v × 257, so that 255 becomes 65535.
Volume widenedVolume(const Volume& v) {
  Volume w = Volume::allocate(VoxelType::UInt16, v.extent());
  w.setSpacing(v.spacing());
  w.setUnit(v.unit());
  const auto in = v.voxels<std::uint8_t>();
  auto out = w.voxels<std::uint16_t>();
  for (std::size_t i = 0; i < in.size(); ++i)
    out[i] = static_cast<std::uint16_t>(in[i] * 257u);
  return w;
}

// The sample's slabs, each widened as it is read.
class WidenedSlabs final : public SlabSource {
 public:
  explicit WidenedSlabs(std::shared_ptr<const SlabSource> narrow) : narrow_(std::move(narrow)) {}
  std::vector<Volume> readSlab(std::size_t frame, std::size_t z0, std::size_t z1) const override {
    std::vector<Volume> wide;
    for (const Volume& v : narrow_->readSlab(frame, z0, z1))
      wide.push_back(widenedVolume(v));
    return wide;
  }

 private:
  std::shared_ptr<const SlabSource> narrow_;
};

Dataset widened(const Dataset& sample) {
  Dataset wide(sample.channels(), 1);
  parallelFor(0, sample.channelCount(), 0,
              [&](std::size_t c) { wide.setVolume(c, 0, widenedVolume(sample.volume(c))); });
  return wide;
}

void runSample(const SampleCliOptions& o) {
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
  if (!o.zarr.empty()) {
    if (!o.output.empty())
      throw CLI::ValidationError("output", "give an output file or --zarr, not both");
    SlabSeries series = sampleSeries(options);
    if (o.bits == 16) {
      series.shape.type = VoxelType::UInt16;
      series.slabs = std::make_shared<WidenedSlabs>(series.slabs);
    }
    writePyramidWithProgress(series, o.zarr, o.pyramid);
    return;
  }
  if (o.output.empty())
    throw CLI::ValidationError("output", "give an output file (or --zarr STORE)");
  const auto start = std::chrono::steady_clock::now();
  Dataset sample = generateSample(options);
  if (o.bits == 16)
    sample = widened(sample);
  const std::filesystem::path out(o.output);
  std::string written = o.output;
  if (out.extension() == ".nrrd") {
    // One file per channel (NAME-c0.nrrd, …), for volumes beyond TIFF's 4 GiB.
    written.clear();
    for (std::size_t c = 0; c < sample.channelCount(); ++c) {
      const std::filesystem::path file =
          out.parent_path() / (out.stem().string() + "-c" + std::to_string(c) + ".nrrd");
      writeNrrd(sample.volume(c), file);
      written += (c ? ", " : "") + file.string();
    }
  } else {
    writeImageJHyperstack(sample, o.output);
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("wrote %s: %zu × %zu × %zu × %zu channels, %s, in %.2f s\n", written.c_str(),
              options.size.x, options.size.y, options.size.z, options.channels,
              std::string(toString(sample.type())).c_str(), seconds);
}

}  // namespace

void addSampleCommand(CLI::App& app) {
  auto options = std::make_shared<SampleCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "sample",
      "Write the procedural sample dataset (fibres, nuclei, muscle) as an ImageJ TIFF, or as "
      "NRRD files, one per channel, or as a multiscale OME-Zarr store (--zarr)");
  cmd->add_option("output", options->output,
                  "Output .tif file, or NAME.nrrd for NAME-c0.nrrd, NAME-c1.nrrd, …");
  cmd->add_option("--size", options->size, "Size in voxels: X,Y,Z")->capture_default_str();
  cmd->add_option("--channels", options->channels, "Number of channels (1-4)")
      ->check(CLI::Range(1, 4))
      ->capture_default_str();
  cmd->add_option("--seed", options->seed, "Random seed")->capture_default_str();
  cmd->add_option("--bits", options->bits, "8, or 16 (the 8-bit values × 257)")
      ->check(CLI::IsMember({8, 16}))
      ->capture_default_str();
  cmd->add_option("--zarr", options->zarr,
                  "Write a multiscale OME-Zarr store instead, drawn and written slab by slab, so "
                  "that it may be far larger than memory");
  addPyramidOptions(*cmd, options->pyramid);
  addMemoryLimitOption(*cmd);
  cmd->callback([options] { runSample(*options); });
}

}  // namespace fluxel::cli

#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cli/Commands.h"
#include "cli/Progress.h"
#include "cli/PyramidOutput.h"
#include "core/Error.h"
#include "io/ReaderRegistry.h"

namespace fluxel::cli {

namespace {

struct ConvertCliOptions {
  std::vector<std::string> inputs;
  std::string output;
  std::string spacing;
  std::optional<std::size_t> series, level;
  bool salvage = false;
  PyramidCliOptions pyramid;
};

void runConvert(const ConvertCliOptions& o) {
  ReadOptions read;
  read.series = o.series;
  read.level = o.level;
  read.salvage = o.salvage;
  if (!o.spacing.empty()) {
    const auto s = parseTriple(o.spacing, "--spacing");
    read.spacing = glm::dvec3(s[0], s[1], s[2]);
  }
  std::vector<std::filesystem::path> paths(o.inputs.begin(), o.inputs.end());
  SlabSeries series = [&] {
    TerminalProgress bar("reading " + paths.front().filename().string());
    read.progress = bar.callback();
    return openSlabSeries(paths, read);
  }();
  for (const std::string& note : series.notes)
    std::fprintf(stderr, "%s: %s\n", series.source.c_str(), note.c_str());
  if (!series.streamed)
    std::fprintf(stderr, "%s: this format is read whole, not slab by slab\n",
                 series.source.c_str());
  writePyramidWithProgress(series, o.output, o.pyramid);
}

}  // namespace

void addConvertCommand(CLI::App& app) {
  auto options = std::make_shared<ConvertCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "convert",
      "Write a dataset as a multiscale OME-Zarr store (NGFF 0.4, Zarr v2): each level half the "
      "one before in x and y (and in z while z is not coarser), read and written slab by slab");
  cmd->add_option("inputs", options->inputs,
                  "Volume file, plane folder or pattern; several: the channels of one dataset")
      ->required();
  cmd->add_option("-o,--output", options->output, "Output store (a folder, NAME.ome.zarr)")
      ->required();
  cmd->add_option("--spacing", options->spacing, "Override the voxel size: X,Y,Z");
  cmd->add_option("--series,--scene", options->series,
                  "Which image of a file holding several, counted from 0 (default: the first)");
  cmd->add_option("--level", options->level,
                  "Which level of an input pyramid, 0 the finest (default: 0)");
  cmd->add_flag("--salvage", options->salvage, "Convert what is readable of a truncated file");
  addPyramidOptions(*cmd, options->pyramid);
  addMemoryLimitOption(*cmd);
  cmd->callback([options] { runConvert(*options); });
}

}  // namespace fluxel::cli

// `fluxel regions`: a dataset's regions (from meshes and label volumes),
// listed with their sizes, written as one label volume, or a channel
// written with what its culling hides set to 0.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "cli/Commands.h"
#include "cli/RenderSetup.h"
#include "core/Error.h"
#include "io/ImageJWriter.h"
#include "io/NrrdWriter.h"
#include "scene/Regions.h"

namespace fluxel::cli {

namespace {

namespace fs = std::filesystem;

struct RegionsCliOptions {
  SceneOptions scene;
  std::size_t dataset = 0;
  std::string labelsOut;
  std::optional<std::size_t> culled;
  std::string culledOut;
};

// An ImageJ TIFF (.tif, .tiff) or a NRRD (.nrrd), by the extension.
void writeVolume(Volume volume, const std::string& name, const std::string& path) {
  const fs::path extension = fs::path(path).extension();
  if (extension == ".nrrd") {
    writeNrrd(volume, path);
    return;
  }
  if (extension != ".tif" && extension != ".tiff")
    throw Error(ErrorCode::InvalidArgument, path,
                "volumes are written as ImageJ TIFF (.tif) or NRRD (.nrrd)");
  Dataset out({ChannelInfo{name, std::nullopt}}, 1);
  out.setVolume(0, 0, std::move(volume));
  writeImageJHyperstack(out, path);
}

void runRegions(const RegionsCliOptions& o) {
  const ProjectScene scene = buildScene(o.scene);
  const Project& p = scene.project;
  if (o.dataset >= p.datasets.size()) {
    throw Error(ErrorCode::InvalidArgument, "--dataset " + std::to_string(o.dataset) +
                                                ": there are " + std::to_string(p.datasets.size()) +
                                                " datasets, numbered from 0");
  }
  const ProjectDataset& ds = p.datasets[o.dataset];
  std::vector<std::uint32_t> values;
  const Volume labels = regionLabels(scene, 0, o.dataset, &values);
  // Voxels of each value: what each region holds where none above it does.
  std::vector<std::size_t> voxels(65536, 0);
  visitVoxelType(labels.type(), [&](auto tag) {
    using T = decltype(tag);
    if constexpr (std::is_integral_v<T>) {
      for (const T v : labels.voxels<T>())
        ++voxels[static_cast<std::size_t>(v)];
    }
  });
  std::printf("dataset %zu '%s': %zu regions\n", o.dataset, ds.name.c_str(), ds.regions.size());
  for (std::size_t r = 0; r < ds.regions.size(); ++r) {
    std::printf("  region %zu  %-32s label %u  %zu voxels\n", r,
                regionName(p, ds.regions[r]).c_str(), values[r], voxels[values[r]]);
  }
  if (!o.labelsOut.empty()) {
    writeVolume(labels.clone(), "regions", o.labelsOut);
    std::printf("wrote %s (%s labels)\n", o.labelsOut.c_str(),
                labels.type() == VoxelType::UInt8 ? "8-bit" : "16-bit");
  }
  if (o.culled) {
    const auto [d, c] = channelAt(scene, *o.culled, "--culled");
    if (o.culledOut.empty())
      throw Error(ErrorCode::InvalidArgument, "--culled needs --culled-out FILE.tif");
    writeVolume(culledChannel(scene, 0, d, c), "culled", o.culledOut);
    std::printf("wrote %s (channel %zu, culled voxels 0)\n", o.culledOut.c_str(), *o.culled);
  }
}

}  // namespace

void addRegionsCommand(CLI::App& app) {
  auto options = std::make_shared<RegionsCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "regions",
      "List a dataset's regions (--region, --mesh, --shape, or a project's), write them as one "
      "label volume, or write a channel with what its culling hides set to 0");
  addSceneOptions(*cmd, options->scene);
  cmd->add_option("--dataset", options->dataset, "The dataset, counted from 0")
      ->capture_default_str();
  cmd->add_option("--labels-out", options->labelsOut,
                  "Write the regions as a label volume (ImageJ TIFF or NRRD by the extension, 8- "
                  "or 16-bit): the value "
                  "of the last region holding each voxel, 0 outside every region");
  cmd->add_option("--culled", options->culled,
                  "A channel (counted from 0 across datasets) to write with its culled voxels "
                  "set to 0 (set culling with --set channel.N.cull=inside|outside and "
                  "channel.N.cull_region=R)");
  cmd->add_option("--culled-out", options->culledOut,
                  "Where --culled writes (ImageJ TIFF or NRRD by the extension)");
  cmd->callback([options] { runRegions(*options); });
}

}  // namespace fluxel::cli

#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/Commands.h"
#include "cli/Progress.h"
#include "io/MeshReader.h"
#include "io/ReaderRegistry.h"

namespace fluxel::cli {

namespace {

struct InfoOptions {
  std::vector<std::string> files;
  bool json = false;
  bool filesAreChannels = false;
  std::string spacing;
  std::string unit;
};

nlohmann::json describe(const Dataset& d) {
  const Extent e = d.extent();
  const glm::dvec3 s = d.spacing();
  nlohmann::json channels = nlohmann::json::array();
  for (const ChannelInfo& c : d.channels()) {
    nlohmann::json entry{{"name", c.name}};
    if (c.color)
      entry["color"] = {c.color->r, c.color->g, c.color->b};
    channels.push_back(entry);
  }
  return {{"file", d.source()},
          {"reader", d.reader()},
          {"size", {e.x, e.y, e.z}},
          {"channels", d.channelCount()},
          {"channel_info", channels},
          {"frames", d.frameCount()},
          {"type", std::string(toString(d.type()))},
          {"spacing", {s.x, s.y, s.z}},
          {"unit", d.unit()},
          {"bytes", d.byteSize()},
          {"streamed", d.isStreamed()}};
}

void printText(const Dataset& d) {
  const Extent e = d.extent();
  const glm::dvec3 s = d.spacing();
  std::printf("%s\n", d.source().c_str());
  std::printf("  reader    %s\n", d.reader().c_str());
  std::printf("  size      %zu × %zu × %zu\n", e.x, e.y, e.z);
  std::printf("  channels  %zu:", d.channelCount());
  for (const ChannelInfo& c : d.channels())
    std::printf(" [%s]", c.name.c_str());
  std::printf("\n  frames    %zu\n", d.frameCount());
  std::printf("  type      %s\n", std::string(toString(d.type())).c_str());
  std::printf("  spacing   %g × %g × %g %s\n", s.x, s.y, s.z, d.unit().c_str());
  std::printf("  memory    %.1f MiB%s\n", static_cast<double>(d.byteSize()) / (1024.0 * 1024.0),
              d.isStreamed() ? " (a time point at a time when shown)" : "");
}

// A mesh file: per part, its vertices, triangles, bounds and whether it is
// closed.
nlohmann::json describeMesh(const std::string& path, const MeshFile& file) {
  nlohmann::json parts = nlohmann::json::array();
  for (const MeshPart& part : file.parts) {
    const MeshBounds b = meshBounds(part.mesh);
    nlohmann::json entry{
        {"name", part.name},
        {"vertices", part.mesh.positions.size()},
        {"triangles", part.mesh.triangles.size()},
        {"bounds", {{"min", {b.min.x, b.min.y, b.min.z}}, {"max", {b.max.x, b.max.y, b.max.z}}}},
        {"closed", meshIsClosed(part.mesh)}};
    if (part.color)
      entry["color"] = {part.color->r, part.color->g, part.color->b};
    parts.push_back(entry);
  }
  return {{"file", path}, {"format", file.format}, {"parts", parts}, {"notes", file.notes}};
}

void printMesh(const std::string& path, const MeshFile& file) {
  std::printf("%s\n  format    %s mesh\n", path.c_str(), file.format.c_str());
  for (const MeshPart& part : file.parts) {
    const MeshBounds b = meshBounds(part.mesh);
    if (file.parts.size() > 1)
      std::printf("  part      %s\n", part.name.c_str());
    std::printf("  vertices  %zu\n  triangles %zu\n", part.mesh.positions.size(),
                part.mesh.triangles.size());
    std::printf("  bounds    x %g … %g, y %g … %g, z %g … %g\n", b.min.x, b.max.x, b.min.y, b.max.y,
                b.min.z, b.max.z);
    std::printf("  closed    %s\n", meshIsClosed(part.mesh) ? "yes (watertight)" : "no");
  }
  for (const std::string& note : file.notes)
    std::printf("  note      %s\n", note.c_str());
}

void run(const InfoOptions& o) {
  // Meshes are described on their own.
  if (!o.filesAreChannels) {
    bool allMeshes = !o.files.empty();
    for (const std::string& f : o.files)
      allMeshes = allMeshes && looksLikeMesh(f);
    if (allMeshes) {
      nlohmann::json out = nlohmann::json::array();
      for (const std::string& f : o.files) {
        MeshReadOptions options;
        TerminalProgress bar("reading " + std::filesystem::path(f).filename().string());
        options.progress = bar.callback();
        const MeshFile file = readMeshFile(f, options);
        if (o.json)
          out.push_back(describeMesh(f, file));
        else
          printMesh(f, file);
      }
      if (o.json)
        std::cout << (out.size() == 1 ? out[0] : out).dump(2) << "\n";
      return;
    }
  }
  ReadOptions read;
  read.streamFrames = true;  // a series is described without reading its voxels
  if (!o.spacing.empty()) {
    const auto s = parseTriple(o.spacing, "--spacing");
    read.spacing = glm::dvec3(s[0], s[1], s[2]);
  }
  if (!o.unit.empty())
    read.unit = o.unit;

  std::vector<Dataset> datasets;
  if (o.filesAreChannels) {
    std::vector<std::filesystem::path> paths(o.files.begin(), o.files.end());
    datasets.push_back(openChannels(paths, read));
  } else {
    for (const std::string& f : o.files)
      datasets.push_back(openDataset(f, read));
  }
  if (o.json) {
    nlohmann::json out = nlohmann::json::array();
    for (const Dataset& d : datasets)
      out.push_back(describe(d));
    std::cout << (out.size() == 1 ? out[0] : out).dump(2) << "\n";
  } else {
    for (const Dataset& d : datasets)
      printText(d);
  }
}

}  // namespace

void addInfoCommand(CLI::App& app) {
  auto options = std::make_shared<InfoOptions>();
  CLI::App* cmd = app.add_subcommand("info",
                                     "Describe volume files (size, channels, type, spacing) or "
                                     "mesh files (vertices, triangles, bounds, closed)");
  cmd->add_option("files", options->files,
                  "TIFF/OME-TIFF/LSM/NRRD files, folders of single-plane TIFFs, patterns "
                  "such as 'stack/z*.tif', or meshes (OBJ, PLY, STL, glTF, Amira .surf)")
      ->required();
  cmd->add_flag("--json", options->json, "Print JSON (an object, or an array for several files)");
  cmd->add_flag("--files-are-channels", options->filesAreChannels,
                "Combine all given files as the channels of one dataset");
  cmd->add_option("--spacing", options->spacing, "Override the voxel size: X,Y,Z");
  cmd->add_option("--unit", options->unit, "Override the unit of the voxel size");
  cmd->callback([options] { run(*options); });
}

}  // namespace fluxel::cli

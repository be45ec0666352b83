#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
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
  std::optional<std::size_t> series;
  bool salvage = false;
};

nlohmann::json channelJson(const ChannelInfo& c) {
  nlohmann::json entry{{"name", c.name}};
  if (c.color)
    entry["color"] = {c.color->r, c.color->g, c.color->b};
  if (c.displayRange)
    entry["display_range"] = {c.displayRange->x, c.displayRange->y};
  return entry;
}

std::string channelText(const ChannelInfo& c) {
  std::string text = "[" + c.name + "]";
  if (c.color) {
    char hex[16];
    std::snprintf(hex, sizeof hex, " #%02X%02X%02X", static_cast<int>(c.color->r * 255.0f + 0.5f),
                  static_cast<int>(c.color->g * 255.0f + 0.5f),
                  static_cast<int>(c.color->b * 255.0f + 0.5f));
    text += hex;
  }
  return text;
}

// One image of a file holding several, from its metadata alone.
nlohmann::json describeSeries(const SeriesInfo& s, std::size_t index) {
  nlohmann::json channels = nlohmann::json::array();
  for (const ChannelInfo& c : s.channels)
    channels.push_back(channelJson(c));
  nlohmann::json levels = nlohmann::json::array();
  for (const Extent& e : s.levels)
    levels.push_back({e.x, e.y, e.z});
  return {{"series", index},
          {"name", s.name},
          {"size", {s.extent.x, s.extent.y, s.extent.z}},
          {"channels", s.channels.size()},
          {"channel_info", channels},
          {"frames", s.frames},
          {"type", std::string(toString(s.type))},
          {"spacing", {s.spacing.x, s.spacing.y, s.spacing.z}},
          {"unit", s.unit},
          {"tiles", s.tiles},
          {"levels", levels},
          {"notes", s.notes}};
}

void printSeries(const SeriesInfo& s, std::size_t index, const char* indent) {
  std::printf("%sseries %zu%s%s\n", indent, index, s.name.empty() ? "" : ": ", s.name.c_str());
  std::printf("%s  size      %zu × %zu × %zu\n", indent, s.extent.x, s.extent.y, s.extent.z);
  std::printf("%s  channels  %zu:", indent, s.channels.size());
  for (const ChannelInfo& c : s.channels)
    std::printf(" %s", channelText(c).c_str());
  std::printf("\n%s  frames    %zu\n", indent, s.frames);
  std::printf("%s  type      %s\n", indent, std::string(toString(s.type)).c_str());
  std::printf("%s  spacing   %g × %g × %g %s\n", indent, s.spacing.x, s.spacing.y, s.spacing.z,
              s.unit.c_str());
  if (s.tiles > 1)
    std::printf("%s  tiles     %zu, placed into each plane\n", indent, s.tiles);
  if (s.levels.size() > 1) {
    std::printf("%s  levels    %zu:", indent, s.levels.size());
    for (const Extent& e : s.levels)
      std::printf(" %zu×%zu×%zu", e.x, e.y, e.z);
    std::printf("\n");
  }
  for (const std::string& note : s.notes)
    std::printf("%s  note      %s\n", indent, note.c_str());
}

nlohmann::json describe(const Dataset& d) {
  const Extent e = d.extent();
  const glm::dvec3 s = d.spacing();
  nlohmann::json channels = nlohmann::json::array();
  for (const ChannelInfo& c : d.channels())
    channels.push_back(channelJson(c));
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
          {"streamed", d.isStreamed()},
          {"notes", d.notes()}};
}

void printDatasetText(const Dataset& d) {
  const Extent e = d.extent();
  const glm::dvec3 s = d.spacing();
  std::printf("%s\n", d.source().c_str());
  std::printf("  reader    %s\n", d.reader().c_str());
  std::printf("  size      %zu × %zu × %zu\n", e.x, e.y, e.z);
  std::printf("  channels  %zu:", d.channelCount());
  for (const ChannelInfo& c : d.channels())
    std::printf(" %s", channelText(c).c_str());
  std::printf("\n  frames    %zu\n", d.frameCount());
  std::printf("  type      %s\n", std::string(toString(d.type())).c_str());
  std::printf("  spacing   %g × %g × %g %s\n", s.x, s.y, s.z, d.unit().c_str());
  std::printf("  memory    %.1f MiB%s\n", static_cast<double>(d.byteSize()) / (1024.0 * 1024.0),
              d.isStreamed() ? " (a time point at a time when shown)" : "");
  for (const std::string& note : d.notes())
    std::printf("  note      %s\n", note.c_str());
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

void runInfo(const InfoOptions& o) {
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

  read.series = o.series;
  read.salvage = o.salvage;
  // Files of several images are described from their metadata: every
  // series, or the one --series names.
  if (!o.filesAreChannels) {
    nlohmann::json out = nlohmann::json::array();
    bool anySeries = false;
    for (const std::string& f : o.files) {
      std::vector<SeriesInfo> series = listSeries(f, read);
      for (SeriesInfo& s : series) {
        if (read.spacing)
          s.spacing = *read.spacing;
        if (read.unit)
          s.unit = *read.unit;
      }
      if (series.empty()) {
        out.push_back(nullptr);
        continue;
      }
      anySeries = true;
      const std::string reader(ReaderRegistry::instance().readerFor(f).name());
      std::vector<std::string> names;
      for (const SeriesInfo& s : series)
        names.push_back(s.name);
      const std::size_t first = o.series ? chooseSeries(f, read, names) : 0;
      const std::size_t last = o.series ? first + 1 : series.size();
      nlohmann::json list = nlohmann::json::array();
      for (std::size_t i = first; i < last; ++i)
        list.push_back(describeSeries(series[i], i));
      out.push_back(
          {{"file", f}, {"reader", reader}, {"series_count", series.size()}, {"series", list}});
      if (!o.json) {
        std::printf("%s\n  reader    %s\n  holds     %zu series%s\n", f.c_str(), reader.c_str(),
                    series.size(),
                    series.size() > 1 && !o.series ? " (open one with --series N)" : "");
        for (std::size_t i = first; i < last; ++i)
          printSeries(series[i], i, "  ");
      }
    }
    if (anySeries) {
      // Files of one image among them are described as always.
      for (std::size_t i = 0; i < o.files.size(); ++i) {
        if (!out[i].is_null())
          continue;
        const Dataset d = openDataset(o.files[i], read);
        if (o.json)
          out[i] = describe(d);
        else
          printDatasetText(d);
      }
      if (o.json)
        std::cout << (out.size() == 1 ? out[0] : out).dump(2) << "\n";
      return;
    }
  }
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
      printDatasetText(d);
  }
}

}  // namespace

void addInfoCommand(CLI::App& app) {
  auto options = std::make_shared<InfoOptions>();
  CLI::App* cmd = app.add_subcommand("info",
                                     "Describe volume files (size, channels, type, spacing) or "
                                     "mesh files (vertices, triangles, bounds, closed)");
  cmd->add_option("files", options->files,
                  "TIFF/OME-TIFF/LSM/NRRD, CZI, LIF, ND2 files, OME-Zarr stores, folders of "
                  "single-plane TIFFs, patterns "
                  "such as 'stack/z*.tif', or meshes (OBJ, PLY, STL, glTF, Amira .surf)")
      ->required();
  cmd->add_flag("--json", options->json, "Print JSON (an object, or an array for several files)");
  cmd->add_flag("--files-are-channels", options->filesAreChannels,
                "Combine all given files as the channels of one dataset");
  cmd->add_option("--spacing", options->spacing, "Override the voxel size: X,Y,Z");
  cmd->add_option("--unit", options->unit, "Override the unit of the voxel size");
  cmd->add_option("--series,--scene", options->series,
                  "Describe only this image of a file holding several (CZI scenes, LIF "
                  "images, ND2 positions, OME-Zarr series), counted from 0");
  addMemoryLimitOption(*cmd);
  cmd->add_flag("--salvage", options->salvage,
                "Open what is readable of a truncated file (TIFF, OME-TIFF, ImageJ, raw NRRD): the "
                "complete time points, or the complete z planes of the first; notes say what "
                "was left out");
  cmd->callback([options] { runInfo(*options); });
}

}  // namespace fluxel::cli

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "cli/Commands.h"
#include "cli/Progress.h"
#include "core/Error.h"
#include "core/WorldFrame.h"
#include "io/MeshWriter.h"
#include "io/ReaderRegistry.h"
#include "process/Isosurface.h"
#include "process/MeshProcessing.h"

namespace fluxel::cli {

namespace {

struct SurfaceCliOptions {
  std::string input;
  std::string output;
  std::size_t channel = 0;
  std::size_t frame = 0;
  std::optional<double> threshold;
  std::optional<double> label;
  std::size_t smooth = 0;
  std::optional<double> decimate;
  std::string spacing;
  unsigned threads = 0;
};

// A number as the user reads it: thousands apart.
std::string grouped(std::size_t n) {
  std::string digits = std::to_string(n);
  for (std::size_t at = digits.size(); at > 3; at -= 3)
    digits.insert(at - 3, ",");
  return digits;
}

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

void runSurface(const SurfaceCliOptions& o) {
  if (!o.threshold && !o.label)
    throw Error(ErrorCode::InvalidArgument, "give --threshold T or --label V");
  if (meshFormatFor(o.output).empty()) {
    throw Error(ErrorCode::InvalidArgument, o.output,
                "is not a mesh file name: use .obj, .ply or .stl");
  }
  ReadOptions read;
  if (!o.spacing.empty()) {
    const auto s = parseTriple(o.spacing, "--spacing");
    read.spacing = glm::dvec3(s[0], s[1], s[2]);
  }
  Dataset d;
  {
    TerminalProgress bar("reading " + std::filesystem::path(o.input).filename().string());
    read.progress = bar.callback();
    d = openDataset(o.input, read);
  }
  if (o.channel >= d.channelCount()) {
    throw Error(ErrorCode::InvalidArgument, o.input,
                "has " + std::to_string(d.channelCount()) +
                    " channels (numbered from 0), no channel " + std::to_string(o.channel));
  }
  if (o.frame >= d.frameCount()) {
    throw Error(ErrorCode::InvalidArgument, o.input,
                "has " + std::to_string(d.frameCount()) +
                    " time points (numbered from 0), no frame " + std::to_string(o.frame));
  }
  const Volume& volume = d.volume(o.channel, o.frame);
  IsosurfaceOptions options;
  options.threshold = o.threshold.value_or(0.0);
  options.label = o.label;
  options.voxelToWorld = voxelToWorld(d.extent(), d.spacing(), {});
  options.threads = o.threads;
  TriangleMesh mesh;
  {
    TerminalProgress bar("surface");
    Task task([&](double f) { bar.update(f); });
    mesh = isosurface(volume, options, task);
  }
  if (mesh.triangles.empty()) {
    const std::string what =
        o.label ? "equal to label " + number(*o.label) : "at or above " + number(*o.threshold);
    throw Error(ErrorCode::InvalidArgument, o.input,
                "no voxel of channel " + std::to_string(o.channel) + " is " + what +
                    ": there is no surface to write");
  }
  if (o.smooth > 0) {
    TerminalProgress bar("smoothing");
    Task task([&](double f) { bar.update(f); });
    SmoothOptions smooth;
    smooth.iterations = o.smooth;
    smooth.threads = o.threads;
    smoothMesh(mesh, smooth, task);
  }
  if (o.decimate) {
    TerminalProgress bar("decimating");
    Task task([&](double f) { bar.update(f); });
    decimateMesh(mesh, {*o.decimate}, task);
  }
  writeMeshFile(mesh, o.output);
  const std::string unit = d.unit().empty() ? "voxel units" : d.unit();
  std::printf("wrote %s: %s triangles, %s vertices\n", o.output.c_str(),
              grouped(mesh.triangles.size()).c_str(), grouped(mesh.positions.size()).c_str());
  std::printf("  area            %.6g %s²\n", meshArea(mesh), unit.c_str());
  std::printf("  enclosed volume %.6g %s³\n", meshVolume(mesh), unit.c_str());
  std::printf("  closed          %s\n", meshIsClosed(mesh) ? "yes" : "no");
}

}  // namespace

void addSurfaceCommand(CLI::App& app) {
  auto options = std::make_shared<SurfaceCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "surface",
      "Make the surface of one channel at a threshold, or of one label, as a mesh file in the "
      "data's world frame (µm), closed where objects touch the border");
  cmd->add_option("input", options->input, "Volume file, folder or pattern (as for info)")
      ->required();
  cmd->add_option("-o,--output", options->output, "Mesh file: .obj, .ply (binary) or .stl (binary)")
      ->required();
  cmd->add_option("--channel", options->channel, "Channel (from 0)")->capture_default_str();
  cmd->add_option("--frame", options->frame, "Time point (from 0)")->capture_default_str();
  auto* threshold = cmd->add_option("--threshold", options->threshold,
                                    "Surface around the voxels at or above T (raw voxel units)");
  cmd->add_option("--label", options->label,
                  "Surface of the voxels equal to V (a label volume, or a mask with 1)")
      ->excludes(threshold);
  cmd->add_option("--smooth", options->smooth,
                  "Taubin smoothing iterations (keeps the size; 0 = none)")
      ->capture_default_str();
  cmd->add_option("--decimate", options->decimate,
                  "Keep this fraction of the triangles (0-1], by quadric edge collapse that keeps "
                  "the surface closed")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--spacing", options->spacing, "Override the voxel size: X,Y,Z");
  cmd->add_option("--threads", options->threads, "Threads (0 = all cores)")->capture_default_str();
  cmd->callback([options] { runSurface(*options); });
}

}  // namespace fluxel::cli

#include <algorithm>
#include <chrono>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/Commands.h"
#include "core/Error.h"
#include "core/Parallel.h"
#include "core/WorldFrame.h"
#include "io/ReaderRegistry.h"
#include "process/Isosurface.h"
#include "process/MedianFilter.h"
#include "process/MeshProcessing.h"

namespace fluxel::cli {

namespace {

struct LoadBenchOptions {
  std::string file;
  int runs = 5;
};

// Loads the whole file `runs` times (every voxel is decoded into memory) and
// reports the median wall time.
void runLoad(const LoadBenchOptions& o) {
  std::vector<double> ms;
  std::size_t bytes = 0;
  std::string reader;
  for (int r = 0; r < o.runs; ++r) {
    const auto start = std::chrono::steady_clock::now();
    const Dataset d = openDataset(o.file);
    const auto stop = std::chrono::steady_clock::now();
    ms.push_back(std::chrono::duration<double, std::milli>(stop - start).count());
    bytes = d.byteSize();
    reader = d.reader();
  }
  const double med = medianOf(ms);
  const nlohmann::json out{
      {"benchmark", "load"},
      {"file", o.file},
      {"reader", reader},
      {"runs", o.runs},
      {"bytes", bytes},
      {"median_ms", med},
      {"min_ms", *std::min_element(ms.begin(), ms.end())},
      {"mib_per_s", static_cast<double>(bytes) / (1024.0 * 1024.0) / (med / 1000.0)}};
  std::cout << out.dump(2) << "\n";
}

struct MedianBenchOptions {
  std::string file;
  int runs = 5;
  unsigned threads = 0;
  std::size_t channel = 0;
  std::size_t size = 3;
  std::optional<std::size_t> zRadius;
  std::string simd;  // empty: the best this CPU has
};

const char* simdName(MedianSimd simd) {
  switch (simd) {
    case MedianSimd::Avx512:
      return "avx512";
    case MedianSimd::Avx2:
      return "avx2";
    case MedianSimd::Baseline:
      break;
  }
  return "baseline";
}

// Median-filters one channel (frame 0) `runs` times and reports the median
// wall time, allocation of the result included, as a user waits for it.
void runMedian(const MedianBenchOptions& o) {
  const Dataset d = openDataset(o.file);
  if (o.channel >= d.channelCount()) {
    throw Error(ErrorCode::InvalidArgument, o.file,
                "has no channel " + std::to_string(o.channel) + " (numbered from 0)");
  }
  const Volume& v = d.volume(o.channel);
  MedianOptions options;
  options.radius = o.size / 2;
  options.zRadius = o.zRadius;
  options.threads = o.threads;
  for (MedianSimd simd : {MedianSimd::Baseline, MedianSimd::Avx2, MedianSimd::Avx512}) {
    if (o.simd == simdName(simd))
      options.simd = simd;
  }
  std::vector<double> ms;
  for (int r = 0; r < o.runs; ++r) {
    const auto start = std::chrono::steady_clock::now();
    const Volume out = medianFilter(v, options);
    const auto stop = std::chrono::steady_clock::now();
    ms.push_back(std::chrono::duration<double, std::milli>(stop - start).count());
  }
  const double med = medianOf(ms);
  const Extent e = v.extent();
  const std::size_t rz = o.zRadius.value_or(options.radius);
  const nlohmann::json out{
      {"benchmark", "median"},
      {"file", o.file},
      {"channel", o.channel},
      {"size", {e.x, e.y, e.z}},
      {"type", std::string(toString(v.type()))},
      {"window",
       std::to_string(o.size) + "x" + std::to_string(o.size) + "x" + std::to_string(2 * rz + 1)},
      {"threads", resolveThreads(o.threads, e.y * e.z)},
      {"simd", simdName(options.simd.value_or(bestMedianSimd()))},
      {"runs", o.runs},
      {"median_ms", med},
      {"min_ms", *std::min_element(ms.begin(), ms.end())},
      {"mvoxels_per_s", static_cast<double>(v.voxelCount()) / 1e6 / (med / 1000.0)}};
  std::cout << out.dump(2) << "\n";
}

struct SurfaceBenchOptions {
  std::string file;
  int runs = 5;
  unsigned threads = 0;
  std::size_t channel = 0;
  double threshold = 0.0;
};

// Makes the isosurface of one channel (frame 0) `runs` times, the file read
// once beforehand, and reports the median wall time and the surface.
void runSurface(const SurfaceBenchOptions& o) {
  const Dataset d = openDataset(o.file);
  if (o.channel >= d.channelCount()) {
    throw Error(ErrorCode::InvalidArgument, o.file,
                "has no channel " + std::to_string(o.channel) + " (numbered from 0)");
  }
  const Volume& v = d.volume(o.channel);
  IsosurfaceOptions options;
  options.threshold = o.threshold;
  options.voxelToWorld = voxelToWorld(d.extent(), d.spacing(), {});
  options.threads = o.threads;
  std::vector<double> ms;
  TriangleMesh mesh;
  for (int r = 0; r < o.runs; ++r) {
    mesh = TriangleMesh();
    const auto start = std::chrono::steady_clock::now();
    mesh = isosurface(v, options);
    const auto stop = std::chrono::steady_clock::now();
    ms.push_back(std::chrono::duration<double, std::milli>(stop - start).count());
  }
  const Extent e = v.extent();
  const nlohmann::json out{{"benchmark", "surface"},
                           {"file", o.file},
                           {"channel", o.channel},
                           {"threshold", o.threshold},
                           {"size", {e.x, e.y, e.z}},
                           {"type", std::string(toString(v.type()))},
                           {"threads", resolveThreads(o.threads, e.z + 1)},
                           {"runs", o.runs},
                           {"median_ms", medianOf(ms)},
                           {"min_ms", *std::min_element(ms.begin(), ms.end())},
                           {"triangles", mesh.triangles.size()},
                           {"vertices", mesh.positions.size()},
                           {"area", meshArea(mesh)},
                           {"volume", meshVolume(mesh)},
                           {"closed", meshIsClosed(mesh)}};
  std::cout << out.dump(2) << "\n";
}

}  // namespace

void addBenchCommand(CLI::App& app) {
  CLI::App* bench = app.add_subcommand("bench", "Measure the speed of fluxel's parts");
  bench->require_subcommand(1);
  auto load = std::make_shared<LoadBenchOptions>();
  CLI::App* cmd = bench->add_subcommand("load", "Time loading every voxel of a file");
  cmd->add_option("file", load->file, "Volume file")->required();
  cmd->add_option("--runs", load->runs, "Number of timed loads")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  addMemoryLimitOption(*cmd);
  cmd->callback([load] { runLoad(*load); });

  auto med = std::make_shared<MedianBenchOptions>();
  CLI::App* m = bench->add_subcommand("median", "Time the median filter on one channel");
  m->add_option("file", med->file, "Volume file")->required();
  m->add_option("--threads", med->threads, "Threads (0 = all cores)")->capture_default_str();
  m->add_option("--runs", med->runs, "Number of timed runs")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  m->add_option("--channel", med->channel, "Channel to filter (from 0)")->capture_default_str();
  m->add_option("--size", med->size, "Window N×N×N (3 or 5)")
      ->check(CLI::IsMember({3, 5}))
      ->capture_default_str();
  m->add_option("--z-radius", med->zRadius, "Reach along z (0-2; default: the xy radius)")
      ->check(CLI::Range(0, 2));
  m->add_option("--simd", med->simd, "Code path (default: the best this CPU runs)")
      ->check(CLI::IsMember({"baseline", "avx2", "avx512"}));
  m->callback([med] { runMedian(*med); });

  auto surf = std::make_shared<SurfaceBenchOptions>();
  CLI::App* s = bench->add_subcommand(
      "surface", "Time the isosurface of one channel (the file read once, not timed)");
  s->add_option("file", surf->file, "Volume file")->required();
  s->add_option("--channel", surf->channel, "Channel (from 0)")->capture_default_str();
  s->add_option("--threshold", surf->threshold, "Surface at this value (raw voxel units)")
      ->required();
  s->add_option("--threads", surf->threads, "Threads (0 = all cores)")->capture_default_str();
  s->add_option("--runs", surf->runs, "Number of timed runs")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  s->callback([surf] { runSurface(*surf); });
}

}  // namespace fluxel::cli

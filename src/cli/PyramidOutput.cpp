#include "cli/PyramidOutput.h"

#include <atomic>
#include <csignal>
#include <cstdio>

#include "cli/Commands.h"
#include "cli/Progress.h"
#include "process/Task.h"
#include "scene/Pyramid.h"

namespace fluxel::cli {

namespace {

std::atomic<Task*> interrupted{nullptr};

extern "C" void cancelOnInterrupt(int) {
  if (Task* task = interrupted.load())
    task->cancel();
}

// Ctrl+C cancels the task while this lives.
class InterruptCancels {
 public:
  explicit InterruptCancels(Task& task) {
    interrupted.store(&task);
    previous_ = std::signal(SIGINT, cancelOnInterrupt);
  }
  ~InterruptCancels() {
    std::signal(SIGINT, previous_);
    interrupted.store(nullptr);
  }
  InterruptCancels(const InterruptCancels&) = delete;
  InterruptCancels& operator=(const InterruptCancels&) = delete;

 private:
  void (*previous_)(int) = SIG_DFL;
};

std::string extentText(const Extent& e) {
  return std::to_string(e.x) + "×" + std::to_string(e.y) + "×" + std::to_string(e.z);
}

PyramidOptions pyramidOptions(const PyramidCliOptions& o) {
  PyramidOptions p;
  if (o.chunks.find(',') == std::string::npos) {
    std::size_t used = 0;
    unsigned long n = 0;
    try {
      n = std::stoul(o.chunks, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != o.chunks.size() || n == 0)
      throw CLI::ValidationError("--chunks", "expected N or Z,Y,X");
    p.chunks = {n, n, n};
  } else {
    const auto c = parseTriple(o.chunks, "--chunks");
    for (double v : c) {
      if (v < 1 || v != static_cast<double>(static_cast<std::uint64_t>(v)))
        throw CLI::ValidationError("--chunks", "each size must be a whole number of at least 1");
    }
    p.chunks = {static_cast<std::uint64_t>(c[0]), static_cast<std::uint64_t>(c[1]),
                static_cast<std::uint64_t>(c[2])};
  }
  if (o.compression == "none") {
    p.codec.compression = zarr::Compression::None;
  } else if (o.compression == "blosc") {
    p.codec.compression = zarr::Compression::Blosc;
    p.codec.level = o.compressionLevel.value_or(5);
  } else {
    p.codec.compression = zarr::Compression::Zstd;
    p.codec.level = o.compressionLevel.value_or(3);
  }
  p.reduction = o.downsample == "mode" ? Reduction::Mode : Reduction::Mean;
  p.levels = o.levels;
  p.threads = o.threads;
  p.overwrite = o.overwrite;
  return p;
}

}  // namespace

void addPyramidOptions(CLI::App& cmd, PyramidCliOptions& o) {
  cmd.add_option("--chunks", o.chunks, "Chunk size in voxels: N, or Z,Y,X")->capture_default_str();
  cmd.add_option("--compression", o.compression, "How chunks are stored")
      ->check(CLI::IsMember({"zstd", "blosc", "none"}))
      ->capture_default_str();
  cmd.add_option("--compression-level", o.compressionLevel,
                 "zstd 1-19 (default 3), Blosc (zstd inside) 1-9 (default 5)")
      ->check(CLI::Range(1, 19));
  cmd.add_option("--downsample", o.downsample,
                 "mean (intensities) or mode (labels: the most frequent of each block)")
      ->check(CLI::IsMember({"mean", "mode"}))
      ->capture_default_str();
  cmd.add_option("--levels", o.levels,
                 "Levels to write, level 0 included (default: until x and y fit in one chunk)")
      ->check(CLI::Range(1, 32));
  cmd.add_option("--threads", o.threads, "Threads (0 = all cores)")->capture_default_str();
  cmd.add_flag("--overwrite", o.overwrite, "Replace the output store if it exists");
}

void writePyramidWithProgress(const SlabSeries& series, const std::string& output,
                              const PyramidCliOptions& o) {
  const PyramidOptions options = pyramidOptions(o);
  if (options.codec.compression == zarr::Compression::Blosc && options.codec.level > 9)
    throw CLI::ValidationError("--compression-level", "Blosc's levels are 1 to 9");
  PyramidReport report;
  {
    TerminalProgress bar("writing " + std::filesystem::path(output).filename().string());
    Task task([&bar](double f) { bar.update(f); });
    InterruptCancels interrupt(task);
    report = writePyramid(series, output, options, task);
  }
  const PyramidLevel& first = report.levels.front();
  const PyramidLevel& last = report.levels.back();
  const double mb = static_cast<double>(report.bytesIn) / 1e6;
  std::printf(
      "wrote %s: %zu levels (%s to %s), %zu channels%s, %s; %.1f MB of voxels stored in "
      "%.1f MB, %.2f s, %.0f MB/s\n",
      output.c_str(), report.levels.size(), extentText(first.extent).c_str(),
      extentText(last.extent).c_str(), series.shape.channels,
      series.frames > 1 ? (" × " + std::to_string(series.frames) + " time points").c_str() : "",
      std::string(toString(series.shape.type)).c_str(), mb,
      static_cast<double>(report.bytesOut) / 1e6, report.seconds,
      report.seconds > 0 ? mb / report.seconds : 0.0);
}

}  // namespace fluxel::cli

#include <algorithm>
#include <chrono>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/Commands.h"
#include "io/ReaderRegistry.h"

namespace fluxel::cli {

namespace {

struct LoadBenchOptions {
  std::string file;
  int runs = 5;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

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
  const double med = median(ms);
  const nlohmann::json out{{"benchmark", "load"},
                           {"file", o.file},
                           {"reader", reader},
                           {"runs", o.runs},
                           {"bytes", bytes},
                           {"median_ms", med},
                           {"min_ms", *std::min_element(ms.begin(), ms.end())},
                           {"mib_per_s", static_cast<double>(bytes) / (1024.0 * 1024.0) / (med / 1000.0)}};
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
  cmd->callback([load] { runLoad(*load); });
}

}  // namespace fluxel::cli

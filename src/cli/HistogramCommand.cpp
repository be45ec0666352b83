#include <algorithm>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/Commands.h"
#include "core/Error.h"
#include "io/PngFile.h"
#include "io/ReaderRegistry.h"
#include "process/AutoLevels.h"
#include "process/Histogram.h"
#include "process/HistogramImage.h"

namespace fluxel::cli {

namespace {

struct HistogramCliOptions {
  std::string input;
  std::optional<std::size_t> channel;
  bool json = false;
  std::string png;
  unsigned threads = 0;
};

struct ChannelResult {
  std::size_t channel;
  Histogram2D joint;
  AutoLevels levels;
};

nlohmann::json toJson(const Dataset& d, const ChannelResult& r) {
  const Histogram2D& h = r.joint;
  // Intensity-major, as numpy.histogram2d(v, g) returns it.
  nlohmann::json joint = nlohmann::json::array();
  for (std::size_t i = 0; i < kHistogramBins; ++i) {
    std::vector<std::uint64_t> row(kHistogramBins);
    for (std::size_t g = 0; g < kHistogramBins; ++g)
      row[g] = h.at(i, g);
    joint.push_back(row);
  }
  return {{"channel", r.channel},
          {"name", d.channels()[r.channel].name},
          {"type", std::string(toString(d.type()))},
          {"voxels", d.volume(r.channel).voxelCount()},
          {"min", h.range.min},
          {"max", h.range.max},
          {"levels",
           {{"low", r.levels.low},
            {"high", r.levels.high},
            {"background", r.levels.background},
            {"noise", r.levels.noise}}},
          {"intensity_edges", h.intensityEdges},
          {"counts", h.intensityHistogram().counts},
          {"gradient_edges", h.gradientEdges},
          {"gradient_factor", h.gradientFactor},
          {"joint", joint}};
}

void printHistogramText(const Dataset& d, const ChannelResult& r) {
  const Histogram2D& h = r.joint;
  std::printf("channel %zu [%s]  %s, values %g..%g\n", r.channel,
              d.channels()[r.channel].name.c_str(), std::string(toString(d.type())).c_str(),
              h.range.min, h.range.max);
  std::printf("  auto levels  low %.4g  high %.4g  (background %.4g, noise σ %.3g)\n", r.levels.low,
              r.levels.high, r.levels.background, r.levels.noise);
  std::printf("  gradient     g = min(1, |∇v| × %.6g)\n", h.gradientFactor);
  // Where the voxels' normalized gradients lie, from the marginal counts.
  std::vector<std::uint64_t> byGradient(kHistogramBins, 0);
  for (std::size_t g = 0; g < kHistogramBins; ++g) {
    for (std::size_t i = 0; i < kHistogramBins; ++i)
      byGradient[g] += h.at(i, g);
  }
  const double total = static_cast<double>(h.total());
  for (double p : {50.0, 99.0}) {
    double seen = 0;
    std::size_t g = 0;
    for (; g + 1 < kHistogramBins; ++g) {
      seen += static_cast<double>(byGradient[g]);
      if (seen >= p / 100 * total)
        break;
    }
    std::printf("  %2.0f %% of voxels have g < %.3f\n", p, h.gradientEdges[g + 1]);
  }
}

// The channels' pictures side by side, 4 black pixels apart.
Image tile(const std::vector<Image>& images) {
  constexpr std::size_t gap = 4;
  const std::size_t w = images.size() * (kHistogramBins + gap) - gap;
  Image out(w, kHistogramBins);
  for (std::size_t k = 0; k < images.size(); ++k) {
    for (std::size_t y = 0; y < kHistogramBins; ++y) {
      std::copy_n(images[k].pixel(0, y), kHistogramBins * 4,
                  out.pixel(k * (kHistogramBins + gap), y));
    }
  }
  for (std::size_t i = 3; i < out.rgba.size(); i += 4)
    out.rgba[i] = 255;
  return out;
}

void runHistogram(const HistogramCliOptions& o) {
  const Dataset d = openDataset(o.input);
  if (o.channel && *o.channel >= d.channelCount()) {
    throw Error(ErrorCode::InvalidArgument, o.input,
                "has " + std::to_string(d.channelCount()) +
                    " channels (numbered from 0), no channel " + std::to_string(*o.channel));
  }
  std::vector<ChannelResult> results;
  for (std::size_t c = 0; c < d.channelCount(); ++c) {
    if (o.channel && c != *o.channel)
      continue;
    const Volume& v = d.volume(c);
    AutoLevelsOptions levels;
    levels.threads = o.threads;
    results.push_back({c, histogram2D(v, o.threads), autoLevels(v, levels)});
  }
  if (!o.png.empty()) {
    std::vector<Image> images;
    for (const ChannelResult& r : results) {
      images.push_back(
          histogramImage(r.joint, d.channels()[r.channel].color.value_or(glm::vec3(1))));
    }
    writePng(tile(images), o.png);
  }
  if (o.json) {
    nlohmann::json channels = nlohmann::json::array();
    for (const ChannelResult& r : results)
      channels.push_back(toJson(d, r));
    const nlohmann::json out{{"file", d.source()}, {"frame", 0}, {"channels", channels}};
    std::cout << out.dump() << "\n";
  } else if (o.png.empty()) {
    for (const ChannelResult& r : results)
      printHistogramText(d, r);
  } else {
    std::printf("wrote %s\n", o.png.c_str());
  }
}

}  // namespace

void addHistogramCommand(CLI::App& app) {
  auto options = std::make_shared<HistogramCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "histogram", "Intensity and intensity × gradient-magnitude histograms, and auto levels");
  cmd->add_option("input", options->input, "Volume file, folder or pattern (as for info)")
      ->required();
  cmd->add_option("--channel", options->channel, "Only this channel (from 0); default all");
  cmd->add_flag("--json", options->json, "Print the histograms and levels as JSON");
  cmd->add_option("-o,--output", options->png,
                  "Write the 2D histograms as a PNG (log scale, one panel a channel)");
  cmd->add_option("--threads", options->threads, "Threads (0 = all cores)")->capture_default_str();
  cmd->callback([options] { runHistogram(*options); });
}

}  // namespace fluxel::cli

#include <algorithm>
#include <chrono>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/Commands.h"
#include "cli/RenderSetup.h"
#include "io/PngFile.h"
#include "render/RenderEngine.h"
#include "render/cpu/CpuRayCaster.h"

namespace fluxel::cli {

namespace {

struct RenderBenchOptions {
  SceneOptions scene;
  int frames = 12;
  std::string renderer = "auto";
  unsigned threads = 0;
  float preview = 1.0f;  // FrameRequest::sampleRateScale
  std::string output;    // where to save the first timed frame
};

// Orbits the camera once around the volume, one frame per step, and reports
// the median frame time. The first frame (shader compilation, texture upload)
// is timed separately.
void runBenchRender(const RenderBenchOptions& o) {
  ProjectScene scene = buildScene(o.scene);
  RenderEngine engine = makeRenderEngine(parseEngineChoice(o.renderer), o.threads);
  Renderer& renderer = *engine.renderer;
  FrameRequest request = frameRequest(scene, o.scene.width, o.scene.height);
  request.sampleRateScale = o.preview;
  const glm::vec3 start = request.view.camera.rotation;
  auto clock = [] { return std::chrono::steady_clock::now(); };
  auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  const auto t0 = clock();
  renderer.render(request);
  const double firstMs = ms(t0, clock());
  std::vector<double> times;
  const auto* cpu = dynamic_cast<const CpuRayCaster*>(&renderer);
  CpuRayCaster::Stats work;  // over the timed frames
  for (int f = 0; f < o.frames; ++f) {
    request.view.camera.rotation =
        start +
        glm::vec3(15.0f, 360.0f * static_cast<float>(f) / static_cast<float>(o.frames), 0.0f);
    request.frameIndex = static_cast<std::uint32_t>(f);
    const auto a = clock();
    const Image image = renderer.render(request);
    times.push_back(ms(a, clock()));
    if (f == 0 && !o.output.empty())
      writePng(image, o.output);
    if (cpu) {
      const CpuRayCaster::Stats s = cpu->lastFrameStats();
      work.rays += s.rays;
      work.samples += s.samples;
      work.shaded += s.shaded;
    }
  }
  double totalMs = 0.0;
  for (double t : times)
    totalMs += t;
  std::sort(times.begin(), times.end());
  const double median = times.size() % 2
                            ? times[times.size() / 2]
                            : 0.5 * (times[times.size() / 2 - 1] + times[times.size() / 2]);
  const char* modes[] = {"layered", "depth", "composite"};
  nlohmann::json out{{"benchmark", "render"},
                     {"renderer", engine.description},
                     {"mode", modes[static_cast<int>(request.view.mode)]},
                     {"width", o.scene.width},
                     {"height", o.scene.height},
                     {"frames", o.frames},
                     {"preview", o.preview},
                     {"first_frame_ms", firstMs},
                     {"median_ms", median},
                     {"min_ms", times.front()},
                     {"max_ms", times.back()}};
  if (cpu) {
    // Per frame, on average, and the rate over all timed frames.
    const double n = static_cast<double>(o.frames);
    out["rays"] = static_cast<double>(work.rays) / n;
    out["samples"] = static_cast<double>(work.samples) / n;
    out["shaded_samples"] = static_cast<double>(work.shaded) / n;
    out["samples_per_s"] = static_cast<double>(work.samples) / (totalMs / 1000.0);
  }
  std::cout << out.dump(2) << "\n";
}

}  // namespace

void addBenchRenderCommand(CLI::App& bench) {
  auto options = std::make_shared<RenderBenchOptions>();
  CLI::App* cmd = bench.add_subcommand("render", "Time frames of an orbiting camera");
  addSceneOptions(*cmd, options->scene);
  cmd->add_option("--frames", options->frames, "Timed frames")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  cmd->add_option("--preview", options->preview,
                  "Draw as the viewer does while the mouse moves: the sample rate scaled by this "
                  "(at 0.5 or less the CPU ray caster reads the data at half resolution)")
      ->check(CLI::Range(0.05f, 1.0f))
      ->capture_default_str();
  cmd->add_option("-o,--output", options->output, "Save the first timed frame as this PNG");
  addRendererOption(*cmd, options->renderer);
  cmd->add_option("--threads", options->threads, "CPU renderers' threads (0: all)")
      ->capture_default_str();
  cmd->callback([options] { runBenchRender(*options); });
}

}  // namespace fluxel::cli

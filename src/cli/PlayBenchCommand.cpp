// `fluxel bench play`: plays a time series as the viewer does while it
// plays (a time point per step, drawn at interactive scale) and times how
// long each step waits for its time point, with the next one read ahead on
// the loader thread and without.
#include <algorithm>
#include <chrono>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/Commands.h"
#include "cli/RenderSetup.h"
#include "core/Error.h"
#include "core/ProcessInfo.h"
#include "render/RenderEngine.h"

namespace fluxel::cli {

namespace {

struct PlayBenchOptions {
  SceneOptions scene;
  std::size_t steps = 60;
  double scale = 0.35;
  std::string renderer = "cpu";
};

// The most resident memory this process has had (VmHWM), in MiB.
double peakMiB() {
  return static_cast<double>(processStatusBytes("VmHWM:")) / (1024.0 * 1024.0);
}

struct Pass {
  std::vector<double> waitMs, drawMs, stepMs;
};

// `steps` time points on from `start`, each waited for (read, or taken from
// the loader thread) and drawn; `ahead` reads the next one meanwhile.
Pass play(ProjectScene& scene, Renderer& renderer, std::size_t start, std::size_t steps, bool ahead,
          std::size_t width, std::size_t height) {
  using Clock = std::chrono::steady_clock;
  auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  const std::size_t points = scene.datasets[0].data->frameCount();
  Pass pass;
  for (std::size_t k = 0; k < steps; ++k) {
    const std::size_t t = (start + k) % points;
    for (ProjectDataset& d : scene.project.datasets)
      d.frame = t;
    const auto t0 = Clock::now();
    showTimePoints(scene, ahead ? 1 : 0, true);
    const auto t1 = Clock::now();
    renderer.render(frameRequest(scene, width, height));
    const auto t2 = Clock::now();
    pass.waitMs.push_back(ms(t0, t1));
    pass.drawMs.push_back(ms(t1, t2));
    pass.stepMs.push_back(ms(t0, t2));
  }
  return pass;
}

nlohmann::json report(const Pass& p) {
  const double step = medianOf(p.stepMs);
  return {{"median_wait_ms", medianOf(p.waitMs)},
          {"max_wait_ms", *std::max_element(p.waitMs.begin(), p.waitMs.end())},
          {"median_draw_ms", medianOf(p.drawMs)},
          {"median_step_ms", step},
          {"steps_per_s", step > 0 ? 1000.0 / step : 0.0}};
}

void runPlayBench(const PlayBenchOptions& o) {
  ProjectScene scene = buildScene(o.scene);
  if (scene.datasets.empty() || !scene.datasets[0].data)
    throw Error(ErrorCode::InvalidArgument, "bench play needs a time series");
  const Dataset& data = *scene.datasets[0].data;
  if (data.frameCount() < 3)
    throw Error(ErrorCode::InvalidArgument, data.source(),
                "holds " + std::to_string(data.frameCount()) +
                    " time points; bench play needs three or more");
  RenderEngine engine = makeRenderEngine(parseEngineChoice(o.renderer));
  const auto side = [&](std::size_t full) {
    return std::max<std::size_t>(1, static_cast<std::size_t>(static_cast<double>(full) * o.scale));
  };
  const std::size_t w = side(o.scene.width), h = side(o.scene.height);
  const std::size_t points = data.frameCount();
  const std::size_t steps = std::min(o.steps, points);
  // Warm: the renderer's first frame, then each pass from time points the
  // other has not left resident.
  engine.renderer->render(frameRequest(scene, w, h));
  const Pass ahead = play(scene, *engine.renderer, 1, steps, true, w, h);
  const Pass alone = play(scene, *engine.renderer, 1 + points / 2, steps, false, w, h);
  const double frameMiB =
      static_cast<double>(data.byteSize()) / static_cast<double>(points) / 1048576.0;
  const nlohmann::json out{{"benchmark", "play"},
                           {"source", data.source()},
                           {"reader", data.reader()},
                           {"streamed", data.isStreamed()},
                           {"time_points", points},
                           {"time_point_mib", frameMiB},
                           {"series_mib", static_cast<double>(data.byteSize()) / 1048576.0},
                           {"budget_mib", static_cast<double>(data.frameBudget()) / 1048576.0},
                           {"renderer", engine.description},
                           {"image", std::to_string(w) + "x" + std::to_string(h)},
                           {"steps", steps},
                           {"read_ahead", report(ahead)},
                           {"no_read_ahead", report(alone)},
                           {"peak_resident_mib", peakMiB()}};
  std::cout << out.dump(2) << "\n";
}

}  // namespace

void addBenchPlayCommand(CLI::App& bench) {
  auto o = std::make_shared<PlayBenchOptions>();
  CLI::App* cmd = bench.add_subcommand(
      "play", "Time playing a time series: the wait for each time point, read ahead and not");
  addSceneOptions(*cmd, o->scene);
  cmd->add_option("--steps", o->steps, "Time points played in each pass (at most all)")
      ->check(CLI::Range(3, 100000))
      ->capture_default_str();
  cmd->add_option("--scale", o->scale, "Drawn at this fraction of --width × --height")
      ->check(CLI::Range(0.01, 1.0))
      ->capture_default_str();
  addRendererOption(*cmd, o->renderer);
  cmd->callback([o] { runPlayBench(*o); });
}

}  // namespace fluxel::cli

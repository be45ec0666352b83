#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "cli/Commands.h"
#include "cli/Progress.h"
#include "cli/RenderSetup.h"
#include "core/Error.h"
#include "io/MovieFile.h"
#include "io/ProjectFile.h"
#include "render/RenderEngine.h"
#include "scene/Movie.h"
#include "scene/MovieRender.h"

namespace fluxel::cli {

namespace {

struct MovieCliOptions {
  SceneOptions scene;
  std::string output, pngDir, spec, renderer = "auto";
  std::string orbit, orbitTiming;
  std::optional<double> seconds, fps, quality, bitrate, timePerSecond;
  bool time = false;
  std::string timeRange;
  bool json = false;
  std::string saveProject, saveSpec, frameProject;
  bool widthGiven = false, heightGiven = false;
};

std::atomic<bool> interrupted{false};

extern "C" void onInterrupt(int) {
  interrupted.store(true);
}

Easing parseEasing(const std::string& name, const std::string& option) {
  const auto& names = easingNames();
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name)
      return static_cast<Easing>(i);
  }
  throw Error(ErrorCode::InvalidArgument,
              option + " " + name + ": expected linear, ease-in, ease-out or ease-in-out");
}

// "y:360", "screen-y:360", "data-z:-90".
MovieOrbit parseOrbit(const std::string& text) {
  const auto fail = [&] {
    throw Error(ErrorCode::InvalidArgument,
                "--orbit " + text +
                    ": expected AXIS:DEGREES, AXIS x, y or z of the screen, or data-x, data-y "
                    "or data-z (e.g. y:360)");
  };
  const std::size_t colon = text.find(':');
  if (colon == std::string::npos)
    fail();
  std::string axis = text.substr(0, colon);
  MovieOrbit orbit;
  if (axis.starts_with("data-")) {
    orbit.frame = OrbitFrame::Data;
    axis = axis.substr(5);
  } else if (axis.starts_with("screen-")) {
    axis = axis.substr(7);
  }
  if (axis != "x" && axis != "y" && axis != "z")
    fail();
  orbit.axis = axis[0] - 'x';
  try {
    std::size_t used = 0;
    orbit.degrees = std::stod(text.substr(colon + 1), &used);
    if (used != text.size() - colon - 1)
      fail();
  } catch (const std::logic_error&) {
    fail();
  }
  return orbit;
}

// The movie: the project's, or --spec's, then the options on top. With
// nothing that moves, a turn about the screen's vertical axis.
MovieSpec movieSpec(const MovieCliOptions& o, const ProjectScene& scene) {
  MovieSpec spec;
  if (!o.spec.empty())
    spec = readMovieFile(o.spec);
  else if (scene.project.movie)
    spec = *scene.project.movie;
  if (o.seconds)
    spec.seconds = *o.seconds;
  if (o.fps)
    spec.fps = *o.fps;
  if (o.widthGiven || spec.width == 0)
    spec.width = o.scene.width;
  if (o.heightGiven || spec.height == 0)
    spec.height = o.scene.height;
  if (!o.orbit.empty())
    spec.orbit = parseOrbit(o.orbit);
  if (!o.orbitTiming.empty()) {
    if (!spec.orbit)
      spec.orbit = MovieOrbit{};
    spec.orbit->timing = parseEasing(o.orbitTiming, "--orbit-timing");
  }
  if (o.time || o.timePerSecond || !o.timeRange.empty()) {
    MovieTimeline time = spec.time.value_or(MovieTimeline{});
    if (o.timePerSecond)
      time.perSecond = *o.timePerSecond;
    if (!o.timeRange.empty()) {
      const std::size_t colon = o.timeRange.find(':');
      try {
        time.first = std::stoul(o.timeRange.substr(0, colon));
        if (colon != std::string::npos)
          time.last = std::stoul(o.timeRange.substr(colon + 1));
      } catch (const std::logic_error&) {
        throw Error(ErrorCode::InvalidArgument,
                    "--time-range " + o.timeRange + ": expected FIRST:LAST, e.g. 0:119");
      }
    }
    spec.time = time;
  }
  if (o.quality)
    spec.encoding.quality = *o.quality;
  if (o.bitrate)
    spec.encoding.bitrateKbps = *o.bitrate;
  if (!spec.orbit && spec.keys.empty() && !spec.time)
    spec.orbit = MovieOrbit{};
  normalizeMovie(spec);
  checkMovieTargets(spec, scene.project);
  return spec;
}

void runMovie(const MovieCliOptions& o) {
  ProjectScene scene = buildScene(o.scene);
  const MovieSpec spec = movieSpec(o, scene);
  const std::size_t frames = movieFrameCount(spec);
  bool saved = false;
  if (!o.saveSpec.empty()) {
    writeMovieFile(spec, o.saveSpec);
    std::fprintf(o.json ? stderr : stdout, "wrote %s\n", o.saveSpec.c_str());
    saved = true;
  }
  if (!o.saveProject.empty()) {
    Project withMovie = scene.project;
    withMovie.movie = spec;
    writeProject(withMovie, o.saveProject);
    std::fprintf(o.json ? stderr : stdout, "wrote %s\n", o.saveProject.c_str());
    saved = true;
  }
  if (!o.frameProject.empty()) {
    const std::size_t colon = o.frameProject.find(':');
    std::size_t k = 0;
    try {
      k = std::stoul(o.frameProject.substr(0, colon));
    } catch (const std::logic_error&) {
      k = frames;
    }
    if (colon == std::string::npos || colon + 1 == o.frameProject.size() || k >= frames)
      throw Error(ErrorCode::InvalidArgument, "--frame-project " + o.frameProject +
                                                  ": expected K:FILE, K a frame from 0 to " +
                                                  std::to_string(frames - 1));
    Project state = movieFrame(spec, scene.project, k, sceneTimePoints(scene));
    state.movie.reset();
    writeProject(state, o.frameProject.substr(colon + 1));
    std::fprintf(o.json ? stderr : stdout, "wrote %s\n", o.frameProject.substr(colon + 1).c_str());
    saved = true;
  }
  MovieOutput output{o.output, o.pngDir};
  if (output.empty()) {
    if (saved)
      return;
    throw Error(ErrorCode::InvalidArgument,
                "say where the movie goes: -o movie.mp4, --png-dir FOLDER, or both");
  }

  RenderEngine engine = makeRenderEngine(parseEngineChoice(o.renderer));
  interrupted.store(false);
  auto previous = std::signal(SIGINT, onInterrupt);
  TerminalProgress bar("movie");
  MovieStats stats;
  try {
    stats = renderMovie(
        *engine.renderer, scene, spec, spec.width, spec.height, output,
        [&](std::size_t done, std::size_t total) {
          if (o.json) {
            std::printf("%s\n", nlohmann::json{{"frame", done}, {"frames", total}}.dump().c_str());
            std::fflush(stdout);
          } else {
            bar.update(static_cast<double>(done) / static_cast<double>(total));
          }
          return !interrupted.load();
        });
  } catch (...) {
    std::signal(SIGINT, previous);
    throw;
  }
  std::signal(SIGINT, previous);
  if (o.json) {
    nlohmann::ordered_json summary = {{"done", true},
                                      {"frames", stats.frames},
                                      {"width", spec.width},
                                      {"height", spec.height},
                                      {"fps", spec.fps},
                                      {"render_s", stats.renderSeconds},
                                      {"encode_s", stats.encodeSeconds},
                                      {"wall_s", stats.wallSeconds}};
    if (!o.output.empty())
      summary["output"] = o.output;
    if (!o.pngDir.empty())
      summary["png_dir"] = o.pngDir;
    std::printf("%s\n", summary.dump().c_str());
    return;
  }
  if (!o.output.empty())
    std::printf("wrote %s (%zu frames, %zu × %zu, %g fps)\n", o.output.c_str(), stats.frames,
                spec.width, spec.height, spec.fps);
  if (!o.pngDir.empty())
    std::printf("wrote %zu frames into %s\n", stats.frames, o.pngDir.c_str());
  std::printf("%.1f s: %.2f s a frame to render, %.3f s to encode and write beside it\n",
              stats.wallSeconds, stats.renderSeconds / static_cast<double>(stats.frames),
              stats.encodeSeconds / static_cast<double>(stats.frames));
}

// The options `movie` and `bench movie` share: the data, the movie, the
// renderer.
void addMovieOptions(CLI::App& cmd, MovieCliOptions& o) {
  addSceneOptions(cmd, o.scene);
  cmd.add_option("--spec", o.spec,
                 "A movie spec (JSON, docs/movies.md); without it, the project's movie");
  cmd.add_option("--orbit", o.orbit,
                 "Turn AXIS:DEGREES over the movie: x, y or z of the screen, or data-x, data-y, "
                 "data-z (default y:360 when nothing else moves)");
  cmd.add_option("--orbit-timing", o.orbitTiming,
                 "The orbit's timing: linear, ease-in, ease-out or ease-in-out");
  cmd.add_option("--seconds", o.seconds, "The movie's length (default 6)");
  cmd.add_option("--fps", o.fps, "Frames per second (default 30)");
  cmd.add_flag("--time", o.time, "Play through the time points, one per movie frame");
  cmd.add_option("--time-points-per-second", o.timePerSecond,
                 "Play through the time points at this rate instead");
  cmd.add_option("--time-range", o.timeRange, "The time points to play: FIRST:LAST");
  cmd.add_option("--quality", o.quality,
                 "H.264 constant quality (x264 CRF: 0 lossless, 18 default, 51 worst)");
  cmd.add_option("--bitrate", o.bitrate, "H.264 bit rate in kbit/s instead of --quality");
  addRendererOption(cmd, o.renderer);
}

void sizesGiven(CLI::App& cmd, MovieCliOptions& o) {
  o.widthGiven = cmd.get_option("--width")->count() > 0;
  o.heightGiven = cmd.get_option("--height")->count() > 0;
}

// Draws the movie's frames alone, then makes the movie (drawing and
// encoding side by side), in one run: how much longer the movie takes.
void runBench(const MovieCliOptions& o) {
  ProjectScene scene = buildScene(o.scene);
  const MovieSpec spec = movieSpec(o, scene);
  RenderEngine engine = makeRenderEngine(parseEngineChoice(o.renderer));
  const std::size_t frames = movieFrameCount(spec);
  using Clock = std::chrono::steady_clock;
  const Clock::time_point t0 = Clock::now();
  for (std::size_t k = 0; k < frames; ++k)
    renderMovieFrame(*engine.renderer, scene, spec, k, spec.width, spec.height);
  const double alone = std::chrono::duration<double>(Clock::now() - t0).count();
  const std::filesystem::path out =
      o.output.empty() ? std::filesystem::temp_directory_path() /
                             ("fluxel-bench-movie-" + std::to_string(::getpid()) + ".mp4")
                       : std::filesystem::path(o.output);
  const MovieStats stats =
      renderMovie(*engine.renderer, scene, spec, spec.width, spec.height, MovieOutput{out, {}});
  const auto bytes = std::filesystem::file_size(out);
  if (o.output.empty())
    std::filesystem::remove(out);
  const double n = static_cast<double>(frames);
  nlohmann::ordered_json report = {{"benchmark", "movie"},
                                   {"renderer", engine.description},
                                   {"frames", frames},
                                   {"width", spec.width},
                                   {"height", spec.height},
                                   {"render_alone_s", alone},
                                   {"movie_s", stats.wallSeconds},
                                   {"s_per_frame_render_alone", alone / n},
                                   {"s_per_frame_movie", stats.wallSeconds / n},
                                   {"encode_s_per_frame", stats.encodeSeconds / n},
                                   {"movie_over_render", stats.wallSeconds / alone},
                                   {"mp4_bytes", bytes}};
  std::printf("%s\n", report.dump(2).c_str());
}

}  // namespace

void addMovieCommand(CLI::App& app) {
  auto options = std::make_shared<MovieCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "movie",
      "Make a movie of volumes or a project: an orbit, keyframes, time points; MP4 (H.264) or "
      "PNG frames, headless");
  addMovieOptions(*cmd, *options);
  cmd->add_option("-o,--output", options->output, "The MP4 file to write");
  cmd->add_option("--png-dir", options->pngDir,
                  "Also (or instead) write each frame as a lossless PNG into this folder");
  cmd->add_flag("--json", options->json,
                "Progress and the summary as JSON lines on stdout, one per frame");
  cmd->add_option("--save-project", options->saveProject,
                  "Also save the project with this movie in it (.fluxel)");
  cmd->add_option("--save-spec", options->saveSpec, "Also save the movie spec (.json)");
  cmd->add_option("--frame-project", options->frameProject,
                  "K:FILE: save the project as movie frame K shows it (what `fluxel render "
                  "FILE` draws)");
  cmd->callback([options, cmd] {
    sizesGiven(*cmd, *options);
    runMovie(*options);
  });
}

void addBenchMovieCommand(CLI::App& bench) {
  auto options = std::make_shared<MovieCliOptions>();
  CLI::App* cmd = bench.add_subcommand(
      "movie", "Time a movie's frames drawn alone, then the movie drawn and encoded");
  addMovieOptions(*cmd, *options);
  cmd->add_option("-o,--output", options->output, "Keep the MP4 here (default: a temporary file)");
  cmd->callback([options, cmd] {
    sizesGiven(*cmd, *options);
    runBench(*options);
  });
}

}  // namespace fluxel::cli

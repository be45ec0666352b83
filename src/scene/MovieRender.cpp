#include "scene/MovieRender.h"

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>

#include "core/Error.h"
#include "io/AtomicFile.h"
#include "io/PngFile.h"
#include "io/VideoEncoder.h"
#include "scene/Movie.h"

namespace fluxel {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Puts the scene's project back when the frame is drawn, or on a throw.
class ProjectSwap {
 public:
  ProjectSwap(ProjectScene& scene, Project frame)
      : scene_(scene), saved_(std::move(scene.project)) {
    scene_.project = std::move(frame);
  }
  ~ProjectSwap() { scene_.project = std::move(saved_); }
  ProjectSwap(const ProjectSwap&) = delete;
  ProjectSwap& operator=(const ProjectSwap&) = delete;

 private:
  ProjectScene& scene_;
  Project saved_;
};

// Frames handed from the drawing thread to the writing one, a few at a
// time: the drawing waits when the writing falls behind.
class FrameQueue {
 public:
  explicit FrameQueue(std::size_t capacity) : capacity_(capacity) {}
  // False when the consumer stopped (it failed).
  bool push(Image image) {
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [&] { return frames_.size() < capacity_ || stopped_; });
    if (stopped_)
      return false;
    frames_.push_back(std::move(image));
    changed_.notify_all();
    return true;
  }
  // Empty after close() once every frame is taken.
  std::optional<Image> pop() {
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [&] { return !frames_.empty() || closed_ || stopped_; });
    if (frames_.empty() || stopped_)
      return std::nullopt;
    Image image = std::move(frames_.front());
    frames_.pop_front();
    changed_.notify_all();
    return image;
  }
  void close() {
    std::lock_guard lock(mutex_);
    closed_ = true;
    changed_.notify_all();
  }
  void stop() {
    std::lock_guard lock(mutex_);
    stopped_ = true;
    changed_.notify_all();
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Image> frames_;
  std::size_t capacity_;
  bool closed_ = false, stopped_ = false;
};

}  // namespace

std::size_t movieWidth(const MovieSpec& spec, std::size_t fallback) {
  return spec.width > 0 ? spec.width : fallback;
}

std::size_t movieHeight(const MovieSpec& spec, std::size_t fallback) {
  return spec.height > 0 ? spec.height : fallback;
}

VideoSettings movieVideoSettings(const MovieSpec& spec, std::size_t width, std::size_t height,
                                 glm::vec3 padColor) {
  VideoSettings video;
  video.width = width;
  video.height = height;
  video.fps = spec.fps;
  video.quality = spec.encoding.quality;
  video.bitrateKbps = spec.encoding.bitrateKbps;
  video.padColor = padColor;
  return video;
}

std::string movieFrameName(std::size_t k) {
  char name[32];
  std::snprintf(name, sizeof name, "frame-%05zu.png", k);
  return name;
}

Image renderMovieFrame(Renderer& renderer, ProjectScene& scene, const MovieSpec& spec,
                       std::size_t k, std::size_t width, std::size_t height) {
  const std::vector<std::size_t> points = sceneTimePoints(scene);
  Project frame = movieFrame(spec, scene.project, k, points);
  // A streamed series reads the next frame's time point while this one draws.
  std::optional<Project> upcoming;
  if (k + 1 < movieFrameCount(spec))
    upcoming = movieFrame(spec, scene.project, k + 1, points);
  ProjectSwap swap(scene, std::move(frame));
  if (upcoming)
    showTimePoints(scene, *upcoming);
  else
    showTimePoints(scene, 0);
  return renderLayout(renderer, scene, width, height);
}

MovieStats renderMovie(Renderer& renderer, ProjectScene& scene, const MovieSpec& spec,
                       std::size_t width, std::size_t height, const MovieOutput& output,
                       const std::function<bool(std::size_t, std::size_t)>& progress) {
  if (output.empty())
    throw Error(ErrorCode::InvalidArgument, "a movie needs an MP4 file or a PNG folder to go to");
  checkMovieTargets(spec, scene.project);
  const std::size_t frames = movieFrameCount(spec);
  if (!output.pngDir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(output.pngDir, ec);
    if (ec)
      throw Error(ErrorCode::WriteFailed, output.pngDir,
                  "could not make the folder: " + ec.message());
  }
  MovieStats stats;
  stats.frames = frames;
  const Clock::time_point start = Clock::now();

  // Draws every frame, handing each to `write` on the writing thread.
  auto produce = [&](const std::function<void(const Image&)>& write) {
    FrameQueue queue(3);
    std::exception_ptr failure;
    double writing = 0.0;
    std::thread writer([&] {
      try {
        while (std::optional<Image> image = queue.pop()) {
          const Clock::time_point t0 = Clock::now();
          write(*image);
          writing += secondsSince(t0);
        }
      } catch (...) {
        failure = std::current_exception();
        queue.stop();
      }
    });
    try {
      for (std::size_t k = 0; k < frames; ++k) {
        const Clock::time_point t0 = Clock::now();
        Image image = renderMovieFrame(renderer, scene, spec, k, width, height);
        stats.renderSeconds += secondsSince(t0);
        if (!queue.push(std::move(image)))
          break;  // the writer failed: its error is thrown below
        if (progress && !progress(k + 1, frames))
          throw Error(ErrorCode::Cancelled, "the movie was cancelled");
      }
    } catch (...) {
      queue.stop();
      writer.join();
      throw;
    }
    queue.close();
    writer.join();
    if (failure)
      std::rethrow_exception(failure);
    stats.encodeSeconds = writing;
  };

  std::size_t written = 0;
  auto writePngFrame = [&](const Image& image) {
    if (!output.pngDir.empty())
      writePng(image, output.pngDir / movieFrameName(written));
    ++written;
  };
  if (output.video.empty()) {
    produce(writePngFrame);
  } else {
    const VideoSettings video = movieVideoSettings(
        spec, width, height,
        scene.project.views.empty() ? glm::vec3(0.0f)
                                    : scene.project.views.front().settings.background);
    writeFileAtomically(output.video, [&](const std::filesystem::path& temp) {
      try {
        VideoEncoder encoder(temp, video);
        produce([&](const Image& image) {
          encoder.add(image);
          writePngFrame(image);
        });
        encoder.finish();
      } catch (const Error& e) {
        // The encoder names the temporary file; the user knows the movie's.
        if (e.path() != temp)
          throw;
        throw Error(e.code(), output.video, e.reason());
      }
    });
  }
  stats.wallSeconds = secondsSince(start);
  return stats;
}

}  // namespace fluxel

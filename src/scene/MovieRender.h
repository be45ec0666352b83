#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>

#include "core/Image.h"
#include "core/Movie.h"
#include "io/VideoEncoder.h"
#include "render/FrameRequest.h"
#include "scene/ProjectScene.h"

namespace fluxel {

// Where a movie goes: an MP4 file, a folder of PNG frames, or both.
struct MovieOutput {
  std::filesystem::path video;   // empty: none
  std::filesystem::path pngDir;  // empty: none; frames frame-00000.png, …
  bool empty() const { return video.empty() && pngDir.empty(); }
};

struct MovieStats {
  std::size_t frames = 0;
  double renderSeconds = 0.0;  // drawing the frames, summed
  double encodeSeconds = 0.0;  // encoding and writing them (beside the drawing)
  double wallSeconds = 0.0;    // the whole movie
};

// The size a movie is drawn at: the spec's where it has one, else the
// given one.
std::size_t movieWidth(const MovieSpec& spec, std::size_t fallback);
std::size_t movieHeight(const MovieSpec& spec, std::size_t fallback);

// How a movie's frames of width × height are encoded (io/VideoEncoder.h):
// the spec's rate and encoding, odd sizes padded in `padColor`.
VideoSettings movieVideoSettings(const MovieSpec& spec, std::size_t width, std::size_t height,
                                 glm::vec3 padColor);

// The file name of frame k in a PNG sequence.
std::string movieFrameName(std::size_t k);

// Frame k of the movie of `scene`, its project as the movie's start: the
// layout as `fluxel render` draws it, at the state movieFrame gives. The
// scene's project is that state while it draws and is put back after.
Image renderMovieFrame(Renderer& renderer, ProjectScene& scene, const MovieSpec& spec,
                       std::size_t k, std::size_t width, std::size_t height);

// Every frame of the movie, drawn on this thread while another encodes and
// writes the ones drawn, so that the movie takes little longer than its
// frames do. `progress` hears (frames done, frames in all) after each frame;
// returning false cancels: the function then throws Error(Cancelled). The
// MP4 is written under a temporary name and renamed into place once it is
// complete, so an error or a cancel leaves no part of a movie under its
// name; each PNG appears whole (io/PngFile.h).
MovieStats renderMovie(Renderer& renderer, ProjectScene& scene, const MovieSpec& spec,
                       std::size_t width, std::size_t height, const MovieOutput& output,
                       const std::function<bool(std::size_t, std::size_t)>& progress = {});

}  // namespace fluxel

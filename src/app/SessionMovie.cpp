// The session's time series and movie: the time point shown, the project's
// movie spec (undo steps) and the movie frame previewed in the views.
#include <algorithm>

#include "app/Session.h"
#include "app/StateCommand.h"
#include "core/Error.h"
#include "render/RenderEngine.h"
#include "scene/Movie.h"

namespace fluxel::app {

std::size_t Session::timePoints() const {
  std::size_t points = 1;
  for (const SceneDataset& d : scene_.datasets) {
    if (d.data)
      points = std::max(points, d.data->frameCount());
  }
  return points;
}

std::size_t Session::timePoint() const {
  std::size_t point = 0;
  for (std::size_t d = 0; d < scene_.datasets.size(); ++d) {
    if (scene_.datasets[d].data)
      point = std::max(point, scene_.project.datasets[d].frame);
  }
  return point;
}

void Session::setTimePoint(std::size_t point, int ahead, bool wrap) {
  point = std::min(point, timePoints() - 1);
  bool changed = false;
  for (std::size_t d = 0; d < scene_.datasets.size(); ++d) {
    const SceneDataset& sd = scene_.datasets[d];
    if (!sd.data || sd.data->frameCount() == 0)
      continue;
    const std::size_t frame = std::min(point, sd.data->frameCount() - 1);
    if (scene_.project.datasets[d].frame != frame) {
      scene_.project.datasets[d].frame = frame;
      changed = true;
    }
  }
  if (!changed)
    return;
  // Resampling for the world frame reads the time point shown before: it
  // stops (and starts again for the new one) before that one may go.
  stopPlacing();
  try {
    showTimePoints(scene_, ahead, wrap);
  } catch (const Error&) {
    // The views say what cannot be read when they ask for their frames.
  }
  emit timeChanged(point);
  emit settingsChanged();
}

MovieSpec Session::movie() const {
  if (scene_.project.movie)
    return *scene_.project.movie;
  MovieSpec spec;
  spec.orbit = MovieOrbit{};
  return spec;
}

namespace {

using MovieCommand = StateCommand<std::optional<MovieSpec>, &Session::applyMovie>;

}  // namespace

void Session::setMovie(const MovieSpec& movie, const QString& text) {
  MovieSpec normalized = movie;
  normalizeMovie(normalized);
  undo_.push(new MovieCommand(*this, scene_.project.movie, normalized, text));
}

void Session::applyMovie(const std::optional<MovieSpec>& movie) {
  scene_.project.movie = movie;
  if (moviePreview_) {
    const std::size_t frames = movieFrameCount(this->movie());
    moviePreview_ = std::min(*moviePreview_, frames - 1);
  }
  emit movieChanged();
  if (moviePreview_)
    emit settingsChanged();
}

MovieStats Session::renderMovie(const MovieOutput& output, std::size_t width, std::size_t height,
                                const std::function<bool(std::size_t, std::size_t)>& progress) {
  stopPlacing();  // the movie's time points replace the ones it reads
  RenderEngine engine = makeRenderEngine(EngineChoice::Auto);
  MovieSpec spec = movie();
  spec.width = width;
  spec.height = height;
  return fluxel::renderMovie(*engine.renderer, scene_, spec, width, height, output, progress);
}

void Session::setMoviePreview(std::optional<std::size_t> frame) {
  if (frame)
    frame = std::min(*frame, movieFrameCount(movie()) - 1);
  if (frame == moviePreview_)
    return;
  const bool wasPreviewing = moviePreview_.has_value();
  moviePreview_ = frame;
  // Scrubbing through the movie draws like a drag: quickly, then refined.
  if (frame && wasPreviewing)
    emit timeChanged(timePoint());
  emit settingsChanged();
}

}  // namespace fluxel::app

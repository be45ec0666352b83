#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>
#include <utility>
#include <vector>

#include "core/SettingsSchema.h"

namespace fluxel {

// How a movie moves from one state to the next: the fraction of the way
// done as a function of the fraction of the time gone (docs/movies.md).
enum class Easing : std::uint8_t { Linear, EaseIn, EaseOut, EaseInOut };

// Names as written in movie specs: "linear", "ease-in", "ease-out", "ease-in-out".
const std::vector<std::string_view>& easingNames();
// s in [0, 1] → the eased fraction, 0 at 0 and 1 at 1, monotone.
double ease(Easing easing, double s);

// A turn of the camera over the whole movie: `degrees` about an axis of the
// screen (x right, y up, z towards the viewer) or of the data (its voxel
// axes as the world frame has them).
enum class OrbitFrame : std::uint8_t { Screen, Data };
struct MovieOrbit {
  int axis = 1;  // 0, 1, 2: x, y, z
  OrbitFrame frame = OrbitFrame::Screen;
  double degrees = 360.0;
  Easing timing = Easing::Linear;
  bool operator==(const MovieOrbit&) const = default;
};

// Playing through a time series: from time point `first` to `last` (the
// last the data have when unset), one time point per movie frame when
// `perSecond` is 0, else `perSecond` time points per second of movie.
// After the last time point the movie holds it.
struct MovieTimeline {
  std::size_t first = 0;
  std::optional<std::size_t> last;
  double perSecond = 0.0;
  bool operator==(const MovieTimeline&) const = default;
};

// A keyframe: at `time` seconds, any subset of the settings: view keys
// (camera.* included) for every view, channel keys per channel (counted
// across the datasets, as `--set channel.N.key`), mesh keys per mesh.
// Each key's value moves towards the next keyframe that holds the same key,
// eased as this keyframe's `easing` says.
struct MovieKey {
  double time = 0.0;
  Easing easing = Easing::Linear;
  SettingsPatch view;
  std::vector<std::pair<std::size_t, SettingsPatch>> channels;
  std::vector<std::pair<std::size_t, SettingsPatch>> meshes;
};

// How the movie file is encoded: H.264 at a constant quality (x264's CRF:
// 0 is lossless, 18 visually lossless, 23 its default, 51 the worst), or at
// a bit rate when `bitrateKbps` is set.
struct MovieEncoding {
  double quality = 18.0;
  double bitrateKbps = 0.0;
};

// A movie: what `fluxel movie` and the viewer's movie panel make, saved in
// the project and in its own file (io/MovieFile.h). Its frames are the
// project's state at times k / fps, k = 0 … frameCount − 1.
struct MovieSpec {
  double fps = 30.0;
  double seconds = 6.0;
  std::size_t width = 0, height = 0;  // 0: the size the command asks for
  std::optional<MovieOrbit> orbit;
  std::optional<MovieTimeline> time;
  std::vector<MovieKey> keys;  // in time order
  MovieEncoding encoding;
};

// round(seconds · fps), at least 1.
std::size_t movieFrameCount(const MovieSpec& spec);

// Sorts keys by time (stable: keys at one time keep their order) and
// checks the spec: fps, seconds, sizes and key times in range; throws
// Error(InvalidArgument) naming what is wrong.
void normalizeMovie(MovieSpec& spec);

}  // namespace fluxel

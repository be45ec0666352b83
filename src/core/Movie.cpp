#include "core/Movie.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/Error.h"

namespace fluxel {

const std::vector<std::string_view>& easingNames() {
  static const std::vector<std::string_view> names = {"linear", "ease-in", "ease-out",
                                                      "ease-in-out"};
  return names;
}

double ease(Easing easing, double s) {
  s = std::clamp(s, 0.0, 1.0);
  // Quadratic: ease-in starts at rest, ease-out ends at rest, ease-in-out
  // is ease-in then ease-out, each over half the time and half the way.
  switch (easing) {
    case Easing::Linear:
      return s;
    case Easing::EaseIn:
      return s * s;
    case Easing::EaseOut:
      return 1.0 - (1.0 - s) * (1.0 - s);
    case Easing::EaseInOut:
      return s < 0.5 ? 2.0 * s * s : 1.0 - 2.0 * (1.0 - s) * (1.0 - s);
  }
  return s;
}

std::size_t movieFrameCount(const MovieSpec& spec) {
  const double frames = std::round(spec.seconds * spec.fps);
  return frames < 1.0 ? 1 : static_cast<std::size_t>(frames);
}

void normalizeMovie(MovieSpec& spec) {
  auto fail = [](const std::string& what) { throw Error(ErrorCode::InvalidArgument, what); };
  if (!(spec.fps >= 1.0 && spec.fps <= 240.0))
    fail("fps must be between 1 and 240, not " + std::to_string(spec.fps));
  if (!(spec.seconds > 0.0 && spec.seconds <= 3600.0))
    fail("seconds must be more than 0 and at most 3600, not " + std::to_string(spec.seconds));
  if (spec.width > 16384 || spec.height > 16384)
    fail("width and height must be at most 16384");
  if (spec.orbit && (spec.orbit->axis < 0 || spec.orbit->axis > 2))
    fail("the orbit's axis must be x, y or z");
  if (spec.orbit && !std::isfinite(spec.orbit->degrees))
    fail("the orbit's degrees must be a number");
  if (spec.time && !(spec.time->perSecond >= 0.0 && spec.time->perSecond <= 1000.0))
    fail("time points per second must be between 0 and 1000");
  if (spec.time && spec.time->last && *spec.time->last < spec.time->first)
    fail("the last time point comes before the first");
  if (!(spec.encoding.quality >= 0.0 && spec.encoding.quality <= 51.0))
    fail("quality must be between 0 (lossless) and 51");
  if (!(spec.encoding.bitrateKbps >= 0.0 && spec.encoding.bitrateKbps <= 1e6))
    fail("bitrate must be between 0 and 1000000 kbit/s");
  for (std::size_t i = 0; i < spec.keys.size(); ++i) {
    if (!std::isfinite(spec.keys[i].time) || spec.keys[i].time < 0.0)
      fail("keyframe " + std::to_string(i) + "'s time must be 0 or more seconds");
  }
  std::stable_sort(spec.keys.begin(), spec.keys.end(),
                   [](const MovieKey& a, const MovieKey& b) { return a.time < b.time; });
}

}  // namespace fluxel

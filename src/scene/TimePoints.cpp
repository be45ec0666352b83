// The time points a scene shows: each dataset's made resident with the next
// read ahead (streamed series), and each time point's own auto levels for
// channels drawn with levels_per_time_point.
#include <algorithm>
#include <optional>

#include "process/AutoLevels.h"
#include "scene/ProjectScene.h"

namespace fluxel {

void showTimePoints(ProjectScene& scene, int step, bool wrap) {
  for (std::size_t d = 0; d < scene.datasets.size() && d < scene.project.datasets.size(); ++d) {
    if (!scene.datasets[d].data)
      continue;
    Dataset& data = *scene.datasets[d].data;
    const std::size_t frame = scene.project.datasets[d].frame;
    const auto frames = static_cast<long long>(data.frameCount());
    long long next = static_cast<long long>(frame) + step;
    if (wrap && frames > 0)
      next = ((next % frames) + frames) % frames;
    std::optional<std::size_t> ahead;
    if (step != 0 && next >= 0 && next < frames)
      ahead = static_cast<std::size_t>(next);
    data.showFrame(frame, ahead);
  }
}

void showTimePoints(ProjectScene& scene, const Project& upcoming) {
  for (std::size_t d = 0; d < scene.datasets.size() && d < scene.project.datasets.size(); ++d) {
    if (!scene.datasets[d].data)
      continue;
    std::optional<std::size_t> ahead;
    if (d < upcoming.datasets.size())
      ahead = upcoming.datasets[d].frame;
    scene.datasets[d].data->showFrame(scene.project.datasets[d].frame, ahead);
  }
}

std::pair<float, float> TimePointLevels::range(const Volume& volume) {
  for (auto it = entries_.begin(); it != entries_.end();)
    it = it->second.life.expired() ? entries_.erase(it) : std::next(it);
  Entry& e = entries_[{volume.id(), volume.version()}];
  if (e.life.expired()) {
    const AutoLevels levels = autoLevels(volume);
    e.range = {static_cast<float>(levels.low),
               static_cast<float>(std::max(levels.high, levels.low + 1e-6))};
    e.life = volume.lifetime();
  }
  return e.range;
}

}  // namespace fluxel

#include "scene/Movie.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include "core/Error.h"
#include "render/RayGeometry.h"
#include "scene/ProjectScene.h"

namespace fluxel {

namespace {

bool isRotation(std::string_view key) {
  return key == "camera.rotation" || key == "rotate";
}

glm::dquat quaternion(const glm::vec3& angles) {
  return glm::quat_cast(glm::dmat3(glm::mat3(cameraRotation(angles))));
}

// One keyframe's patch for a target, with the keyframe's time and easing.
struct Keyed {
  double time;
  Easing easing;
  const SettingsPatch* patch;
};

// What the keyframes make of a target's settings at time t: every key they
// hold, at its interpolated value.
template <typename Owner>
SettingsPatch patchAt(const std::vector<Setting<Owner>>& schema, const std::vector<Keyed>& keyed,
                      double t) {
  struct Point {
    double time;
    Easing easing;
    const SettingValue* value;
  };
  std::vector<std::string> order;
  std::map<std::string, std::vector<Point>> tracks;
  for (const Keyed& k : keyed) {
    for (const auto& [name, value] : k.patch->values) {
      auto [it, added] = tracks.try_emplace(name);
      if (added)
        order.push_back(name);
      it->second.push_back(Point{k.time, k.easing, &value});
    }
  }
  SettingsPatch out;
  for (const std::string& name : order) {
    const Setting<Owner>* setting = findSetting(schema, name);
    if (!setting)
      throw Error(ErrorCode::InvalidArgument, "unknown setting '" + name + "'");
    const std::vector<Point>& track = tracks[name];
    if (t <= track.front().time) {
      out.values.emplace_back(name, *track.front().value);
      continue;
    }
    if (t >= track.back().time) {
      out.values.emplace_back(name, *track.back().value);
      continue;
    }
    std::size_t i = 0;
    while (!(track[i].time <= t && t < track[i + 1].time))
      ++i;  // found: the ends were handled above
    const double s = (t - track[i].time) / (track[i + 1].time - track[i].time);
    out.values.emplace_back(name, interpolateSetting(*setting, *track[i].value, *track[i + 1].value,
                                                     ease(track[i].easing, s)));
  }
  return out;
}

std::string keyName(const MovieKey& key, std::size_t index) {
  char time[32];
  std::snprintf(time, sizeof time, "%g", key.time);
  return "keyframe " + std::to_string(index) + " (at " + time + " s)";
}

// Channel n counted across the datasets: (dataset, channel), or false.
bool channelAt(const Project& project, std::size_t n, std::size_t& dataset, std::size_t& channel) {
  for (std::size_t d = 0; d < project.datasets.size(); ++d) {
    const std::size_t count = project.datasets[d].channels.size();
    if (n < count) {
      dataset = d;
      channel = n;
      return true;
    }
    n -= count;
  }
  return false;
}

std::size_t channelTotal(const Project& project) {
  std::size_t total = 0;
  for (const ProjectDataset& d : project.datasets)
    total += d.channels.size();
  return total;
}

}  // namespace

template <typename Owner>
SettingValue interpolateSetting(const Setting<Owner>& setting, const SettingValue& a,
                                const SettingValue& b, double s) {
  if (a.index() != b.index())
    throw Error(ErrorCode::InvalidArgument,
                "keyframes give '" + std::string(setting.key) + "' values of different types");
  switch (setting.type) {
    case SettingType::Float: {
      const double x = std::get<double>(a), y = std::get<double>(b);
      double v = x + s * (y - x);
      if (setting.key == "camera.zoom" && x > 0.0 && y > 0.0)
        v = std::exp(std::log(x) + s * (std::log(y) - std::log(x)));
      if (setting.wholeNumber)
        v = std::round(v);
      return std::clamp(v, std::min(x, y), std::max(x, y));
    }
    case SettingType::Color:
    case SettingType::Vector: {
      const glm::vec3 x = std::get<glm::vec3>(a), y = std::get<glm::vec3>(b);
      if (setting.type == SettingType::Vector && isRotation(setting.key))
        return slerpAngles(x, y, s);
      return x + static_cast<float>(s) * (y - x);
    }
    case SettingType::Bool:
    case SettingType::Choice:
    case SettingType::IndexList:
      return s >= 1.0 ? b : a;
  }
  return a;
}

template SettingValue interpolateSetting(const Setting<ChannelSettings>&, const SettingValue&,
                                         const SettingValue&, double);
template SettingValue interpolateSetting(const Setting<ViewSettings>&, const SettingValue&,
                                         const SettingValue&, double);
template SettingValue interpolateSetting(const Setting<MeshSettings>&, const SettingValue&,
                                         const SettingValue&, double);

glm::vec3 slerpAngles(const glm::vec3& a, const glm::vec3& b, double s) {
  const glm::dquat p = quaternion(a);
  glm::dquat q = quaternion(b);
  // q and -q are one rotation: take the one nearer p, the shorter arc.
  double cosine = glm::dot(p, q);
  if (cosine < 0.0) {
    q = -q;
    cosine = -cosine;
  }
  glm::dquat r;
  if (cosine > 0.9999995) {  // nearly equal: the chord is the arc
    r = glm::normalize(p + s * (q - p));
  } else {
    const double angle = std::acos(std::min(cosine, 1.0));
    const double sine = std::sin(angle);
    r = (std::sin((1.0 - s) * angle) / sine) * p + (std::sin(s * angle) / sine) * q;
  }
  return rotationAngles(glm::mat4(glm::mat4_cast(glm::quat(r))));
}

std::size_t movieTimePoint(const MovieSpec& spec, std::size_t k) {
  if (!spec.time)
    return 0;
  const MovieTimeline& time = *spec.time;
  std::size_t step = k;
  if (time.perSecond > 0.0)
    step = static_cast<std::size_t>(
        std::floor(static_cast<double>(k) * time.perSecond / spec.fps + 1e-9));
  std::size_t point = time.first + step;
  if (time.last)
    point = std::min(point, *time.last);
  return point;
}

void checkMovieTargets(const MovieSpec& spec, const Project& project) {
  const std::size_t channels = channelTotal(project);
  for (std::size_t i = 0; i < spec.keys.size(); ++i) {
    const MovieKey& key = spec.keys[i];
    for (const auto& [n, patch] : key.channels) {
      if (n >= channels)
        throw Error(ErrorCode::InvalidArgument, keyName(key, i) + " sets channel " +
                                                    std::to_string(n) + ", but the project has " +
                                                    std::to_string(channels) +
                                                    " (counted from 0 across its datasets)");
    }
    for (const auto& [n, patch] : key.meshes) {
      if (n >= project.meshes.size())
        throw Error(ErrorCode::InvalidArgument,
                    keyName(key, i) + " sets mesh " + std::to_string(n) + ", but the project has " +
                        std::to_string(project.meshes.size()) + " (counted from 0)");
    }
  }
}

Project movieFrame(const MovieSpec& spec, const Project& base, std::size_t k,
                   const std::vector<std::size_t>& timePoints) {
  checkMovieTargets(spec, base);
  Project p = base;
  const double t = static_cast<double>(k) / spec.fps;

  std::vector<Keyed> view;
  std::map<std::size_t, std::vector<Keyed>> channels, meshes;
  for (const MovieKey& key : spec.keys) {
    if (!key.view.empty())
      view.push_back({key.time, key.easing, &key.view});
    for (const auto& [n, patch] : key.channels)
      channels[n].push_back({key.time, key.easing, &patch});
    for (const auto& [n, patch] : key.meshes)
      meshes[n].push_back({key.time, key.easing, &patch});
  }
  if (!view.empty()) {
    const SettingsPatch at = patchAt(viewSettingsSchema(), view, t);
    for (ProjectView& v : p.views)
      apply(at, v.settings);
  }
  for (const auto& [n, keyed] : channels) {
    std::size_t d = 0, c = 0;
    channelAt(p, n, d, c);
    apply(patchAt(channelSettingsSchema(), keyed, t), p.datasets[d].channels[c]);
  }
  for (const auto& [n, keyed] : meshes)
    apply(patchAt(meshSettingsSchema(), keyed, t), p.meshes[n].settings);

  if (spec.orbit) {
    const MovieOrbit& orbit = *spec.orbit;
    const std::size_t frames = movieFrameCount(spec);
    const bool turns = orbit.degrees != 0.0 && std::fmod(std::abs(orbit.degrees), 360.0) == 0.0;
    const std::size_t span = turns ? frames : std::max<std::size_t>(frames - 1, 1);
    const double degrees =
        orbit.degrees * ease(orbit.timing, static_cast<double>(k) / static_cast<double>(span));
    glm::vec3 axis(0.0f);
    axis[orbit.axis] = 1.0f;
    const glm::mat4 turn =
        glm::rotate(glm::mat4(1.0f), static_cast<float>(glm::radians(degrees)), axis);
    for (ProjectView& v : p.views) {
      const glm::mat4 r = cameraRotation(v.settings.camera.rotation);
      // A screen axis turns in front of the camera's rotation, as a drag
      // does; a data axis turns the data first.
      v.settings.camera.rotation =
          rotationAngles(orbit.frame == OrbitFrame::Screen ? turn * r : r * turn);
    }
  }

  if (spec.time) {
    const std::size_t point = movieTimePoint(spec, k);
    for (std::size_t d = 0; d < p.datasets.size(); ++d) {
      if (d < timePoints.size() && timePoints[d] > 0)
        p.datasets[d].frame = std::min(point, timePoints[d] - 1);
    }
  }
  return p;
}

std::vector<std::size_t> sceneTimePoints(const ProjectScene& scene) {
  std::vector<std::size_t> points;
  for (const SceneDataset& d : scene.datasets)
    points.push_back(d.data ? d.data->frameCount() : 0);
  return points;
}

void keyChannelLooks(MovieKey& key, const Project& project) {
  std::vector<std::string_view> keys;
  for (const auto& s : channelSettingsSchema()) {
    if (!s.key.starts_with("cull"))
      keys.push_back(s.key);
  }
  key.channels.clear();
  std::size_t n = 0;
  for (const ProjectDataset& d : project.datasets) {
    for (const ChannelSettings& c : d.channels)
      key.channels.emplace_back(n++, capture(c, keys));
  }
}

MovieKey cameraKey(const ViewSettings& view, double time, Easing easing) {
  std::vector<std::string_view> keys;
  for (const auto& s : viewSettingsSchema()) {
    if (s.key.starts_with("camera."))
      keys.push_back(s.key);
  }
  MovieKey key;
  key.time = time;
  key.easing = easing;
  key.view = capture(view, keys);
  return key;
}

}  // namespace fluxel

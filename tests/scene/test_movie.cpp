// Movie frames as project states: easing, interpolation between keyframes,
// the orbit and the timeline (scene/Movie.h).
#include <gtest/gtest.h>

#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "core/Error.h"
#include "render/RayGeometry.h"
#include "scene/Movie.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

Project oneViewTwoChannels() {
  Project p;
  ProjectDataset d;
  d.channels.resize(2);
  p.datasets.push_back(d);
  p.views.push_back(ProjectView{{0}, {}, {}, false, {}});
  return p;
}

SettingsPatch patch(const std::string& key, SettingValue value) {
  SettingsPatch p;
  p.values.emplace_back(key, std::move(value));
  return p;
}

MovieKey viewKey(double time, const std::string& key, SettingValue value,
                 Easing easing = Easing::Linear) {
  MovieKey k;
  k.time = time;
  k.easing = easing;
  k.view = patch(key, std::move(value));
  return k;
}

MovieKey channelKey(double time, std::size_t channel, const std::string& key, SettingValue value) {
  MovieKey k;
  k.time = time;
  k.channels.emplace_back(channel, patch(key, std::move(value)));
  return k;
}

// The angle in degrees between two rotations given as angles, from the
// matrices' distance (‖A − B‖ = 2√2 · sin(θ / 2)), exact near 0 too.
double angleBetween(const glm::vec3& a, const glm::vec3& b) {
  const glm::mat4 ra = cameraRotation(a), rb = cameraRotation(b);
  double sum = 0.0;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      sum += std::pow(double(ra[i][j]) - double(rb[i][j]), 2.0);
  }
  return glm::degrees(2.0 * std::asin(std::min(1.0, std::sqrt(sum) / (2.0 * std::sqrt(2.0)))));
}

MovieSpec spec(double seconds, double fps) {
  MovieSpec s;
  s.seconds = seconds;
  s.fps = fps;
  return s;
}

TEST(MovieEasing, EveryEasingStartsAt0EndsAt1AndNeverGoesBack) {
  for (Easing e : {Easing::Linear, Easing::EaseIn, Easing::EaseOut, Easing::EaseInOut}) {
    EXPECT_DOUBLE_EQ(ease(e, 0.0), 0.0);
    EXPECT_DOUBLE_EQ(ease(e, 1.0), 1.0);
    double last = 0.0;
    for (int i = 1; i <= 100; ++i) {
      const double v = ease(e, i / 100.0);
      EXPECT_GE(v, last);
      last = v;
    }
  }
  // Ease-in starts slowly, ease-out ends slowly, ease-in-out is halfway at half time.
  EXPECT_LT(ease(Easing::EaseIn, 0.1), 0.05);
  EXPECT_GT(ease(Easing::EaseOut, 0.9), 0.95);
  EXPECT_DOUBLE_EQ(ease(Easing::EaseInOut, 0.5), 0.5);
  EXPECT_LT(ease(Easing::EaseInOut, 0.1), 0.05);
}

TEST(MovieSlerp, EndsOnBothKeysAndTakesTheShorterArc) {
  const glm::vec3 a(10.0f, 20.0f, 30.0f), b(-40.0f, 70.0f, 5.0f);
  EXPECT_LT(angleBetween(slerpAngles(a, b, 0.0), a), 1e-3);
  EXPECT_LT(angleBetween(slerpAngles(a, b, 1.0), b), 1e-3);
  // 0° to 350° about y is 10° the short way: the middle is at −5°, not 175°.
  const glm::vec3 mid = slerpAngles(glm::vec3(0.0f), glm::vec3(0.0f, 350.0f, 0.0f), 0.5);
  EXPECT_LT(angleBetween(mid, glm::vec3(0.0f, -5.0f, 0.0f)), 1e-3);
}

TEST(MovieSlerp, MovesAtAConstantRateWithoutJumps) {
  const glm::vec3 a(0.0f, 0.0f, 0.0f), b(80.0f, -60.0f, 120.0f);
  const double total = angleBetween(a, b);
  glm::vec3 previous = a;
  for (int i = 1; i <= 50; ++i) {
    const glm::vec3 now = slerpAngles(a, b, i / 50.0);
    // Each step covers a fiftieth of the arc, even where the angles wrap.
    EXPECT_NEAR(angleBetween(previous, now), total / 50.0, 1e-2) << i;
    previous = now;
  }
}

TEST(MovieFrames, OneKeyAtTimeZeroGivesAConstant) {
  MovieSpec s = spec(2.0, 10.0);
  s.keys.push_back(viewKey(0.0, "camera.zoom", 2.5));
  s.keys.push_back(channelKey(0.0, 1, "alpha", 0.25));
  const Project base = oneViewTwoChannels();
  for (std::size_t k = 0; k < movieFrameCount(s); ++k) {
    const Project p = movieFrame(s, base, k, {});
    EXPECT_FLOAT_EQ(p.views[0].settings.camera.zoom, 2.5f);
    EXPECT_FLOAT_EQ(p.datasets[0].channels[1].alpha, 0.25f);
    EXPECT_FLOAT_EQ(p.datasets[0].channels[0].alpha, base.datasets[0].channels[0].alpha);
  }
}

TEST(MovieFrames, NumbersInterpolateZoomLogarithmicallyAndEachSegmentEasesItsOwnWay) {
  MovieSpec s = spec(4.0, 10.0);
  s.keys.push_back(viewKey(0.0, "camera.zoom", 1.0));
  s.keys.push_back(viewKey(2.0, "camera.zoom", 4.0, Easing::EaseIn));
  s.keys.push_back(viewKey(4.0, "camera.zoom", 16.0));
  s.keys.push_back(channelKey(0.0, 0, "alpha", 0.2));
  s.keys.push_back(channelKey(2.0, 0, "alpha", 0.6));
  const Project base = oneViewTwoChannels();
  // Halfway in time from 1 to 4 is 2, a factor of 2 each way.
  EXPECT_NEAR(movieFrame(s, base, 10, {}).views[0].settings.camera.zoom, 2.0, 1e-5);
  EXPECT_NEAR(movieFrame(s, base, 10, {}).datasets[0].channels[0].alpha, 0.4, 1e-6);
  // The segment from 2 s eases in: at its middle a quarter of the way
  // (in log zoom): 4 · 4^0.25.
  EXPECT_NEAR(movieFrame(s, base, 30, {}).views[0].settings.camera.zoom, 4.0 * std::pow(4.0, 0.25),
              1e-4);
  // After the last key of a setting it holds.
  EXPECT_NEAR(movieFrame(s, base, 35, {}).datasets[0].channels[0].alpha, 0.6, 1e-6);
}

TEST(MovieFrames, ChoicesAndBooleansSwitchAtTheKey) {
  MovieSpec s = spec(2.0, 10.0);
  s.keys.push_back(viewKey(0.0, "mode", std::string("layered")));
  s.keys.push_back(viewKey(1.0, "mode", std::string("composite")));
  s.keys.push_back(channelKey(0.0, 0, "visible", true));
  s.keys.push_back(channelKey(1.0, 0, "visible", false));
  const Project base = oneViewTwoChannels();
  EXPECT_EQ(movieFrame(s, base, 9, {}).views[0].settings.mode, RenderMode::Layered);
  EXPECT_TRUE(movieFrame(s, base, 9, {}).datasets[0].channels[0].visible);
  EXPECT_EQ(movieFrame(s, base, 10, {}).views[0].settings.mode, RenderMode::Composite);
  EXPECT_FALSE(movieFrame(s, base, 10, {}).datasets[0].channels[0].visible);
}

TEST(MovieFrames, KeyedRotationsSlerpAndWholeNumbersRound) {
  MovieSpec s = spec(1.0, 10.0);
  s.keys.push_back(viewKey(0.0, "camera.rotation", glm::vec3(0.0f, 10.0f, 0.0f)));
  s.keys.push_back(viewKey(1.0, "camera.rotation", glm::vec3(0.0f, 350.0f, 0.0f)));
  s.keys.push_back(viewKey(0.0, "peel_layers", 1.0));
  s.keys.push_back(viewKey(1.0, "peel_layers", 4.0));
  const Project p = movieFrame(s, oneViewTwoChannels(), 5, {});
  // 10° to 350° (= −10°) the short way passes through 0°.
  EXPECT_LT(angleBetween(p.views[0].settings.camera.rotation, glm::vec3(0.0f)), 1e-3);
  EXPECT_EQ(p.views[0].settings.peelLayers, 3);  // 2.5 rounds to 3
}

TEST(MovieFrames, AWholeTurnLoopsAndAPartTurnEndsOnItsAngle) {
  const Project base = oneViewTwoChannels();
  MovieSpec s = spec(1.0, 12.0);
  s.orbit = MovieOrbit{1, OrbitFrame::Screen, 360.0, Easing::Linear};
  for (int k = 0; k < 12; ++k) {
    const glm::vec3 r =
        movieFrame(s, base, static_cast<std::size_t>(k), {}).views[0].settings.camera.rotation;
    EXPECT_NEAR(angleBetween(r, glm::vec3(0.0f)), std::min(30.0 * k, 360.0 - 30.0 * k), 1e-3);
  }
  s.orbit->degrees = 90.0;
  const glm::vec3 last = movieFrame(s, base, 11, {}).views[0].settings.camera.rotation;
  EXPECT_LT(angleBetween(last, glm::vec3(0.0f, 90.0f, 0.0f)), 1e-3);
}

TEST(MovieFrames, AScreenOrbitTurnsInFrontOfTheCameraADataOrbitBehindIt) {
  Project base = oneViewTwoChannels();
  base.views[0].settings.camera.rotation = glm::vec3(90.0f, 0.0f, 0.0f);
  MovieSpec s = spec(1.0, 5.0);
  s.orbit = MovieOrbit{1, OrbitFrame::Screen, 90.0, Easing::Linear};
  const glm::mat4 start = cameraRotation(base.views[0].settings.camera.rotation);
  const glm::mat4 turn = glm::rotate(glm::mat4(1.0f), glm::radians(90.0f), glm::vec3(0, 1, 0));
  const glm::vec3 screen = movieFrame(s, base, 4, {}).views[0].settings.camera.rotation;
  EXPECT_LT(angleBetween(screen, rotationAngles(turn * start)), 1e-3);
  s.orbit->frame = OrbitFrame::Data;
  const glm::vec3 data = movieFrame(s, base, 4, {}).views[0].settings.camera.rotation;
  EXPECT_LT(angleBetween(data, rotationAngles(start * turn)), 1e-3);
  EXPECT_GT(angleBetween(screen, data), 60.0);
}

TEST(MovieFrames, TheTimelinePlaysEachTimePointAndHoldsTheLast) {
  Project base = oneViewTwoChannels();
  base.datasets.push_back(base.datasets[0]);
  MovieSpec s = spec(2.0, 10.0);
  s.time = MovieTimeline{};
  const std::vector<std::size_t> points = {5, 1};  // one series, one still
  EXPECT_EQ(movieFrame(s, base, 3, points).datasets[0].frame, 3u);
  EXPECT_EQ(movieFrame(s, base, 12, points).datasets[0].frame, 4u);
  EXPECT_EQ(movieFrame(s, base, 12, points).datasets[1].frame, 0u);
  s.time->perSecond = 2.0;  // a time point every 5 movie frames
  s.time->first = 1;
  EXPECT_EQ(movieFrame(s, base, 4, points).datasets[0].frame, 1u);
  EXPECT_EQ(movieFrame(s, base, 5, points).datasets[0].frame, 2u);
  s.time->last = 2;
  EXPECT_EQ(movieFrame(s, base, 19, points).datasets[0].frame, 2u);
}

TEST(MovieFrames, KeysForChannelsOrMeshesTheProjectLacksAreNamed) {
  MovieSpec s = spec(1.0, 10.0);
  s.keys.push_back(channelKey(0.5, 2, "alpha", 0.5));
  try {
    movieFrame(s, oneViewTwoChannels(), 0, {});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("keyframe 0 (at 0.5 s) sets channel 2"), std::string::npos)
        << e.what();
  }
}

TEST(MovieFrames, TheSpecIsCheckedAndItsKeysSorted) {
  MovieSpec s = spec(1.0, 10.0);
  s.keys.push_back(viewKey(0.8, "camera.zoom", 2.0));
  s.keys.push_back(viewKey(0.2, "camera.zoom", 1.0));
  normalizeMovie(s);
  EXPECT_DOUBLE_EQ(s.keys[0].time, 0.2);
  s.fps = 0.0;
  EXPECT_THROW(normalizeMovie(s), Error);
  EXPECT_EQ(movieFrameCount(spec(6.0, 30.0)), 180u);
  EXPECT_EQ(movieFrameCount(spec(0.01, 30.0)), 1u);
}

TEST(MovieFrames, ACameraKeyHoldsTheWholeCameraAndNothingElse) {
  ViewSettings view;
  view.camera.zoom = 3.0f;
  view.camera.rotation = glm::vec3(1.0f, 2.0f, 3.0f);
  const MovieKey key = cameraKey(view, 1.5);
  EXPECT_DOUBLE_EQ(key.time, 1.5);
  EXPECT_EQ(key.view.values.size(), 6u);  // projection, rotation, zoom, pan x, pan y, fov
  for (const auto& [name, value] : key.view.values)
    EXPECT_TRUE(name.starts_with("camera.")) << name;
}

TEST(MovieFrames, KeyedChannelLooksFadeBetweenKeys) {
  // Two datasets, one and two channels: channels 0, 1, 2 counted across them.
  Project p = oneViewTwoChannels();
  ProjectDataset one;
  one.channels.resize(1);
  p.datasets.insert(p.datasets.begin(), one);
  p.views[0].datasets = {0, 1};
  p.datasets[1].channels[1].alpha = 0.2f;
  p.datasets[1].channels[1].color = {1, 0, 0};
  p.datasets[1].channels[1].cull = CullMode::Inside;
  MovieKey first = cameraKey(p.views[0].settings, 0.0);
  keyChannelLooks(first, p);
  ASSERT_EQ(first.channels.size(), 3u);
  EXPECT_EQ(first.channels[2].first, 2u);
  for (const auto& [name, value] : first.channels[2].second.values)
    EXPECT_FALSE(name.starts_with("cull")) << name;
  p.datasets[1].channels[1].alpha = 0.8f;
  p.datasets[1].channels[1].color = {0, 0, 1};
  MovieKey last = cameraKey(p.views[0].settings, 2.0);
  keyChannelLooks(last, p);

  MovieSpec m = spec(2.0, 10.0);
  m.keys = {first, last};
  const Project middle = movieFrame(m, p, 10, {1, 1});  // t = 1 s
  const ChannelSettings& c = middle.datasets[1].channels[1];
  EXPECT_NEAR(c.alpha, 0.5f, 1e-5);
  EXPECT_NEAR(c.color.r, 0.5f, 1e-5);
  EXPECT_NEAR(c.color.b, 0.5f, 1e-5);
  EXPECT_EQ(c.cull, CullMode::Inside);  // not keyed: the project's
  EXPECT_NEAR(middle.datasets[0].channels[0].alpha, p.datasets[0].channels[0].alpha, 1e-6);
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

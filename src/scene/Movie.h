#pragma once

#include <cstddef>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include "core/Movie.h"
#include "core/Project.h"

namespace fluxel {

struct ProjectScene;

// A movie's frames as states of a project (docs/movies.md). Frame k is the
// state at t = k / fps:
// - every key that keyframes hold moves from the value of the last keyframe
//   at or before t holding it to the value of the next one, eased as the
//   earlier keyframe says; before the first such keyframe and after the
//   last the key holds their value, and keys no keyframe holds keep the
//   project's;
// - numbers and colours interpolate linearly, zoom logarithmically, rotations
//   (camera.rotation, a mesh's rotate) by quaternion slerp along the shorter
//   arc; whole-number settings round; booleans, choices and lists switch at
//   the later keyframe;
// - the orbit turns every view's camera by degrees · ease(k / n) about its
//   axis, on top of the keyframes' rotation, where n is the frame count for
//   a whole number of turns (so the movie loops without a repeated frame)
//   and the frame count − 1 otherwise (so it ends on the angle);
// - the timeline sets every dataset's time point, held at the data's last.

// One key's value between two keyframes' values, `s` the eased fraction in
// [0, 1]; `key` and the schema decide how (see above).
template <typename Owner>
SettingValue interpolateSetting(const Setting<Owner>& setting, const SettingValue& a,
                                const SettingValue& b, double s);

// Rotation angles (degrees about x, then y, then z) a fraction `s` of the
// way from `a` to `b` along the shorter great arc.
glm::vec3 slerpAngles(const glm::vec3& a, const glm::vec3& b, double s);

// The time point movie frame k shows, before it is held at a dataset's last.
std::size_t movieTimePoint(const MovieSpec& spec, std::size_t k);

// The state of `base` at movie frame k. `timePoints` holds, per dataset,
// how many time points its data have (0 when it has none loaded). Throws
// Error(InvalidArgument) naming the keyframe for a channel or mesh the
// project does not have.
Project movieFrame(const MovieSpec& spec, const Project& base, std::size_t k,
                   const std::vector<std::size_t>& timePoints);

// Per dataset of the scene, its data's time points (0 without data).
std::vector<std::size_t> sceneTimePoints(const ProjectScene& scene);

// Checks that every keyframe names channels and meshes the project has;
// throws as movieFrame does.
void checkMovieTargets(const MovieSpec& spec, const Project& project);

// A keyframe holding the view's whole camera (and nothing else) at `time`:
// what "Add keyframe" in the viewer captures.
MovieKey cameraKey(const ViewSettings& view, double time, Easing easing = Easing::Linear);

// Adds to `key` the look of every channel as `project` has it (every key of
// the channel schema but culling; channels counted across the datasets, as
// keyframes count them), so that looks changed between keys fade.
void keyChannelLooks(MovieKey& key, const Project& project);

}  // namespace fluxel

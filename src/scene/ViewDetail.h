#pragma once

// The detail a view needs of a pyramid: which part of a dataset it sees,
// the level whose voxels are about a pixel there, and that part of that
// level read brick by brick (scene/BrickCache.h) into a dataset of its own
// (Dataset::levelBox), which the scene places where the whole has it. A
// view zoomed in on a level too large to hold reads only what it shows.
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/BrickSource.h"
#include "core/Dataset.h"
#include "scene/BrickCache.h"
#include "scene/ProjectScene.h"

namespace fluxel {

// What a view of width × height pixels sees of one of its datasets: a box
// of the voxels of the dataset's whole level (Dataset::wholeExtent), and
// the size a pixel covers at the middle of that box, in the dataset's unit.
// Nullopt when it sees none of it (or does not show it).
struct VisiblePart {
  VoxelBox box;
  double footprint = 0.0;
};
std::optional<VisiblePart> visiblePart(const ProjectScene& scene, std::size_t view,
                                       std::size_t dataset, std::size_t width, std::size_t height);

// What to read of a pyramid for what the views see.
struct DetailPlan {
  std::size_t level = 0;
  VoxelBox box;        // of that level
  bool whole = false;  // the box is all of the level
  bool operator==(const DetailPlan&) const = default;
};

// The finest level any part needs (voxels no larger than its footprint),
// coarser while the box that covers every part at that level, with a
// margin of an eighth of its size on each side for small moves, takes more
// than `maxBytes`. `parts` are boxes of level `shownLevel`.
DetailPlan planDetail(const BrickSource& source, std::size_t shownLevel,
                      const std::vector<VisiblePart>& parts, std::size_t maxBytes);

// True when data at `shown` (level and box) hold at least the detail of
// `wanted` everywhere `wanted` covers.
bool covers(const DetailPlan& shown, const DetailPlan& wanted, const BrickSource& source);

// What the views need of dataset `dataset` (a level of `source`, all of it
// or a part) beyond what it holds now: planDetail over the parts its views
// see, each at the size `viewSize` gives (nullopt: that view is left out).
// Nullopt when what it holds covers that, when no view sees it, or when it
// holds no level of `source`.
using ViewSize = std::function<std::optional<std::pair<std::size_t, std::size_t>>(std::size_t)>;
std::optional<DetailPlan> wantedDetail(const ProjectScene& scene, std::size_t dataset,
                                       const BrickSource& source, const ViewSize& viewSize,
                                       std::size_t maxBytes);

// A brick cache's budget for parts of `partBytes`: the part, and the
// coarsest level, which is wanted first and stands in for everything.
std::size_t detailCacheBudget(const BrickSource& source, std::size_t partBytes);

// What a part of a dataset keeps of the dataset shown before it: its
// channels, where it came from, its unit and its finest level's spacing.
struct DetailLike {
  std::vector<ChannelInfo> channels;
  std::string source, reader, series, unit;
  glm::dvec3 finestSpacing{1.0};
  explicit DetailLike(const Dataset& data);
};

// The plan's box at time point `frame`, read through `cache` (which it asks
// for those bricks, the coarsest level whole first): a dataset like `like`
// of the box's voxels, with its level box and its level's finest spacing.
// `progress` hears the share of bricks read; returning false cancels
// (Error Cancelled). A brick that cannot be read is an Error naming it.
// `partial`, when given, hears the part as it stands while it is read:
// at once where the coarsest level is in (each finer brick not read yet
// stood in for by the coarser one), then every `partialSeconds` while a
// tenth more of the bricks has arrived, so that a view refines in place.
Dataset readDetail(BrickCache& cache, const DetailPlan& plan, const DetailLike& like,
                   std::size_t frame, const std::function<bool(double)>& progress = {},
                   const std::function<void(Dataset)>& partial = {}, double partialSeconds = 2.0);

// For a picture at rest of width × height pixels a view (the CLI's): each
// dataset of one time point opened from a pyramid at no level of its own
// is replaced by the detail its views need (planDetail, a quarter of
// `memoryLimit` for it), read through a brick cache of its own, where
// what it holds does not cover that. Returns what was read, for the
// user ("sample.ome.zarr: level 0, the part in view, 1024 × 768 × 96").
std::vector<std::string> readViewDetail(ProjectScene& scene, std::size_t width, std::size_t height,
                                        std::size_t memoryLimit,
                                        const std::function<bool(double)>& progress = {});

}  // namespace fluxel

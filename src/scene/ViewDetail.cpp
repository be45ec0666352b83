#include "scene/ViewDetail.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/matrix.hpp>

#include "core/Error.h"
#include "io/ReaderRegistry.h"
#include "render/MeshScene.h"
#include "render/RayGeometry.h"
#include "scene/BrickView.h"

namespace fluxel {

namespace {

glm::dvec3 toVec(Extent e) {
  return {static_cast<double>(e.x), static_cast<double>(e.y), static_cast<double>(e.z)};
}

// The rays of a view cross a box [lo, hi] where (slab test): entry and exit
// along `d` from `o`, or false.
bool crossBox(const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3& lo, const glm::dvec3& hi,
              double& t0, double& t1) {
  t0 = 0.0;
  t1 = std::numeric_limits<double>::max();
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      if (o[a] < lo[a] || o[a] > hi[a])
        return false;
      continue;
    }
    double near = (lo[a] - o[a]) / d[a], far = (hi[a] - o[a]) / d[a];
    if (near > far)
      std::swap(near, far);
    t0 = std::max(t0, near);
    t1 = std::min(t1, far);
  }
  return t0 < t1;
}

// A box of `from`'s voxels as the voxels of level `to` that cover it.
VoxelBox rescaled(const VoxelBox& box, Extent from, Extent to) {
  const glm::dvec3 f = toVec(to) / toVec(from);
  auto lo = [](std::size_t v, double s) {
    return static_cast<std::size_t>(std::floor(static_cast<double>(v) * s));
  };
  auto hi = [](std::size_t v, double s, std::size_t n) {
    return std::min(n, static_cast<std::size_t>(std::ceil(static_cast<double>(v) * s - 1e-9)));
  };
  return {lo(box.x0, f.x),       lo(box.y0, f.y),       lo(box.z0, f.z),
          hi(box.x1, f.x, to.x), hi(box.y1, f.y, to.y), hi(box.z1, f.z, to.z)};
}

VoxelBox unite(const VoxelBox& a, const VoxelBox& b) {
  if (a.empty())
    return b;
  return {std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::min(a.z0, b.z0),
          std::max(a.x1, b.x1), std::max(a.y1, b.y1), std::max(a.z1, b.z1)};
}

// The box grown by an eighth of its size on each side, within the level.
VoxelBox padded(const VoxelBox& b, Extent level) {
  auto grow = [](std::size_t lo, std::size_t hi, std::size_t n, std::size_t& outLo,
                 std::size_t& outHi) {
    const std::size_t margin = (hi - lo + 7) / 8;
    outLo = lo > margin ? lo - margin : 0;
    outHi = std::min(n, hi + margin);
  };
  VoxelBox out;
  grow(b.x0, b.x1, level.x, out.x0, out.x1);
  grow(b.y0, b.y1, level.y, out.y0, out.y1);
  grow(b.z0, b.z1, level.z, out.z0, out.z1);
  return out;
}

// Bytes of the whole bricks that hold `box` of `level`, every channel.
std::size_t brickBytes(const BrickSource& source, std::size_t level, const VoxelBox& box) {
  const Extent b = source.levels()[level].brick;
  auto bricks = [](std::size_t lo, std::size_t hi, std::size_t side) {
    return (hi + side - 1) / side - lo / side;
  };
  const std::size_t n =
      bricks(box.x0, box.x1, b.x) * bricks(box.y0, box.y1, b.y) * bricks(box.z0, box.z1, b.z);
  return n * b.voxelCount() * source.channels() * bytesPerVoxel(source.type());
}

}  // namespace

std::optional<VisiblePart> visiblePart(const ProjectScene& scene, std::size_t view,
                                       std::size_t dataset, std::size_t width, std::size_t height) {
  const ProjectView& v = scene.project.views.at(view);
  if (std::find(v.datasets.begin(), v.datasets.end(), dataset) == v.datasets.end() ||
      !scene.datasets.at(dataset).data || width == 0 || height == 0)
    return std::nullopt;
  const Dataset& data = *scene.datasets[dataset].data;
  const FrameRequest request = viewRequest(scene, view, width, height, WhenMissing::Skip);
  const RayGeometry geo = makeRayGeometry(request);
  // The ray world to the voxels of the whole level.
  const glm::dvec3 origin = data.levelBox() ? toVec(data.levelBox()->origin) : glm::dvec3(0.0);
  const glm::dmat4 worldToVoxel = glm::inverse(datasetGrid(scene, view, dataset).voxelToWorld);
  const glm::dmat4 rayToVoxel = glm::translate(glm::dmat4(1.0), origin) * worldToVoxel *
                                glm::dmat4(glm::inverse(worldToRay(request)));
  const glm::dvec3 n = toVec(data.wholeExtent());
  const glm::dvec3 lo(-0.5), hi = n - 0.5;
  glm::dvec3 seenLo(std::numeric_limits<double>::max()),
      seenHi(std::numeric_limits<double>::lowest());
  bool seen = false;
  auto see = [&](const glm::dvec3& p) {
    seenLo = glm::min(seenLo, p);
    seenHi = glm::max(seenHi, p);
    seen = true;
  };
  // Rays through a grid of pixels, its edges included: where they cross the
  // data. The part seen is convex (a frustum and a box), so its extremes lie
  // on the edge rays or at corners of the box inside the view.
  constexpr std::size_t kSteps = 16;
  for (std::size_t j = 0; j <= kSteps; ++j) {
    for (std::size_t i = 0; i <= kSteps; ++i) {
      const PixelRay ray =
          pixelRay(geo, request, (width - 1) * i / kSteps, (height - 1) * j / kSteps);
      const glm::dvec3 o(rayToVoxel * glm::dvec4(glm::dvec3(ray.origin), 1.0));
      const glm::dvec3 d(rayToVoxel * glm::dvec4(glm::dvec3(ray.dir), 0.0));
      double t0 = 0.0, t1 = 0.0;
      if (crossBox(o, d, lo, hi, t0, t1)) {
        see(o + t0 * d);
        see(o + t1 * d);
      }
    }
  }
  const glm::dmat4 voxelToClip = glm::dmat4(geo.viewProjection) * glm::inverse(rayToVoxel);
  for (int c = 0; c < 8; ++c) {
    const glm::dvec3 corner(c & 1 ? hi.x : lo.x, c & 2 ? hi.y : lo.y, c & 4 ? hi.z : lo.z);
    const glm::dvec4 clip = voxelToClip * glm::dvec4(corner, 1.0);
    if (clip.w > 0.0 && std::abs(clip.x) <= clip.w && std::abs(clip.y) <= clip.w)
      see(corner);
  }
  if (!seen)
    return std::nullopt;
  // A pixel's margin either way, and voxel i covers [i - 0.5, i + 0.5).
  auto first = [](double p, double limit) {
    return static_cast<std::size_t>(std::clamp(std::floor(p + 0.5) - 1.0, 0.0, limit));
  };
  auto last = [](double p, double limit) {
    return static_cast<std::size_t>(std::clamp(std::floor(p + 0.5) + 2.0, 0.0, limit));
  };
  VisiblePart part;
  part.box = {first(seenLo.x, n.x), first(seenLo.y, n.y), first(seenLo.z, n.z),
              last(seenHi.x, n.x),  last(seenHi.y, n.y),  last(seenHi.z, n.z)};
  if (part.box.empty())
    return std::nullopt;
  // A pixel's size at the middle of what is seen, along the screen.
  const glm::dvec3 middle = 0.5 * (seenLo + seenHi) - origin;
  const glm::dmat4 voxelToWorld = glm::inverse(worldToVoxel);
  const glm::vec3 world(voxelToWorld * glm::dvec4(middle, 1.0));
  const glm::dvec3 step(screenDragToWorld(request, world, 1.0f, 0.0f));
  const glm::dvec3 voxels(worldToVoxel * glm::dvec4(step, 0.0));
  part.footprint = glm::length(voxels * data.spacing());
  if (!(part.footprint > 0.0))
    return std::nullopt;
  return part;
}

DetailPlan planDetail(const BrickSource& source, std::size_t shownLevel,
                      const std::vector<VisiblePart>& parts, std::size_t maxBytes) {
  const auto& levels = source.levels();
  shownLevel = std::min(shownLevel, levels.size() - 1);
  VoxelBox box0;
  double footprint = std::numeric_limits<double>::max();
  for (const VisiblePart& p : parts) {
    box0 = unite(box0, rescaled(p.box, levels[shownLevel].extent, levels[0].extent));
    footprint = std::min(footprint, p.footprint);
  }
  DetailPlan plan;
  plan.level = levels.size() - 1;
  plan.box = wholeLevel(source, plan.level);
  plan.whole = true;
  if (box0.empty())
    return plan;
  std::size_t level = levelForFootprint(source, footprint, box0, 0);
  for (;; ++level) {
    const VoxelBox box = padded(boxAtLevel(source, box0, level), levels[level].extent);
    const bool last = level + 1 >= levels.size();
    if (last || maxBytes == 0 || brickBytes(source, level, box) <= maxBytes) {
      plan.level = level;
      plan.box = box;
      break;
    }
  }
  // All of a level that fits in the bound is read whole: a move then needs
  // nothing more of it.
  const VoxelBox whole = wholeLevel(source, plan.level);
  if (plan.box == whole || maxBytes == 0 || brickBytes(source, plan.level, whole) <= maxBytes) {
    plan.box = whole;
    plan.whole = true;
  } else {
    plan.whole = false;
  }
  return plan;
}

bool covers(const DetailPlan& shown, const DetailPlan& wanted, const BrickSource& source) {
  if (shown.level > wanted.level)
    return false;
  if (shown.whole)
    return true;
  const auto& levels = source.levels();
  const VoxelBox at = rescaled(wanted.box, levels[wanted.level].extent, levels[shown.level].extent);
  return shown.box.x0 <= at.x0 && shown.box.y0 <= at.y0 && shown.box.z0 <= at.z0 &&
         shown.box.x1 >= at.x1 && shown.box.y1 >= at.y1 && shown.box.z1 >= at.z1;
}

DetailLike::DetailLike(const Dataset& data)
    : channels(data.channels()),
      source(data.source()),
      reader(data.reader()),
      series(data.series()),
      unit(data.unit()),
      finestSpacing(data.finestSpacing().value_or(data.spacing())) {}

std::optional<DetailPlan> wantedDetail(const ProjectScene& scene, std::size_t dataset,
                                       const BrickSource& source, const ViewSize& viewSize,
                                       std::size_t maxBytes) {
  const Dataset& data = *scene.datasets.at(dataset).data;
  const auto& levels = source.levels();
  const auto shown = std::find_if(levels.begin(), levels.end(), [&](const BrickLevel& l) {
    return l.extent == data.wholeExtent();
  });
  if (shown == levels.end())
    return std::nullopt;
  const auto level = static_cast<std::size_t>(shown - levels.begin());
  std::vector<VisiblePart> parts;
  for (std::size_t v = 0; v < scene.project.views.size(); ++v) {
    const auto size = viewSize(v);
    if (!size)
      continue;
    if (const auto part = visiblePart(scene, v, dataset, size->first, size->second))
      parts.push_back(*part);
  }
  if (parts.empty())
    return std::nullopt;
  DetailPlan now{level, wholeLevel(source, level), true};
  if (const auto& box = data.levelBox()) {
    const Extent e = data.extent();
    now.box = {box->origin.x,       box->origin.y,       box->origin.z,
               box->origin.x + e.x, box->origin.y + e.y, box->origin.z + e.z};
    now.whole = false;
  }
  const DetailPlan plan = planDetail(source, level, parts, maxBytes);
  if (covers(now, plan, source))
    return std::nullopt;  // as fine as the views need where they look, or finer
  return plan;
}

std::size_t detailCacheBudget(const BrickSource& source, std::size_t partBytes) {
  const std::size_t coarsest = source.levels().size() - 1;
  return partBytes + brickBytes(source, coarsest, wholeLevel(source, coarsest));
}

namespace {

Dataset datasetOf(AssembledView&& view, const BrickSource& source, const DetailPlan& plan,
                  const DetailLike& like) {
  Dataset out(like.channels, 1);
  const glm::dvec3 finest = like.finestSpacing;
  const glm::dvec3 spacing =
      finest * (source.levels()[plan.level].spacing / source.levels()[0].spacing);
  for (std::size_t c = 0; c < view.channels.size(); ++c) {
    view.channels[c].setSpacing(spacing);
    view.channels[c].setUnit(like.unit);
    out.setVolume(c, 0, std::move(view.channels[c]));
  }
  out.setSource(like.source);
  out.setReader(like.reader);
  out.setSeries(like.series);
  if (plan.level > 0)
    out.setFinestSpacing(finest);
  if (!plan.whole)
    out.setLevelBox({source.levels()[plan.level].extent, {plan.box.x0, plan.box.y0, plan.box.z0}});
  return out;
}

}  // namespace

Dataset readDetail(BrickCache& cache, const DetailPlan& plan, const DetailLike& like,
                   std::size_t frame, const std::function<bool(double)>& progress,
                   const std::function<void(Dataset)>& partial, double partialSeconds) {
  using Clock = std::chrono::steady_clock;
  const BrickSource& source = cache.source();
  const BrickRequest request{plan.level, frame, plan.box};
  cache.want(wantedFor(source, request));
  // The part as it stands, coarser bricks standing in, once the coarsest
  // level is in (it always is, after the first part): whole at once, then
  // finer as bricks arrive, at most every `partialSeconds` and only for a
  // tenth more of the bricks.
  std::size_t shownFine = 0;
  auto offer = [&] {
    AssembledView view = assemble(cache, request);
    if (view.missing > 0 || view.failed > 0 || view.complete() ||
        (shownFine > 0 && view.fine < shownFine + view.bricks() / 10))
      return;
    shownFine = std::max<std::size_t>(view.fine, 1);
    partial(datasetOf(std::move(view), source, plan, like));
  };
  if (partial)
    offer();
  bool done = false;
  for (;;) {
    bool cancelled = false, due = false;
    const Clock::time_point start = Clock::now();
    done = cache.waitForWanted([&](double f) {
      if (progress && !progress(f)) {
        cancelled = true;
        return false;
      }
      if (partial && std::chrono::duration<double>(Clock::now() - start).count() > partialSeconds) {
        due = true;
        return false;
      }
      return true;
    });
    if (cancelled)
      throw Error(ErrorCode::Cancelled, source.source(), "reading was cancelled");
    if (!due)
      break;
    offer();  // outside the wait: assembling asks the cache for its bricks
  }
  AssembledView view = assemble(cache, request);
  if (view.failed > 0)
    throw Error(ErrorCode::Corrupt, source.source(),
                view.errors.empty() ? "a brick could not be read" : view.errors.front());
  if (!done || !view.complete()) {
    throw Error(ErrorCode::TooLarge, source.source(),
                "the bricks of level " + std::to_string(plan.level) +
                    " the view needs do not fit in the brick cache's budget (" +
                    std::to_string(cache.budget() >> 20) + " MiB)");
  }
  return datasetOf(std::move(view), source, plan, like);
}

std::vector<std::string> readViewDetail(ProjectScene& scene, std::size_t width, std::size_t height,
                                        std::size_t memoryLimit,
                                        const std::function<bool(double)>& progress) {
  std::vector<std::string> done;
  for (std::size_t d = 0; d < scene.datasets.size(); ++d) {
    const DataSource& ds = scene.project.datasets[d].source;
    if (!scene.datasets[d].data || ds.level || ds.paths.size() != 1)
      continue;
    const Dataset& data = *scene.datasets[d].data;
    if (data.frameCount() != 1)
      continue;
    ReadOptions read;
    read.series = ds.series;
    std::shared_ptr<const BrickSource> source = openBrickSource(ds.paths[0], read);
    if (!source || source->levels().size() < 2)
      continue;
    const std::optional<DetailPlan> wanted = wantedDetail(
        scene, d, *source, [&](std::size_t) { return std::optional(std::pair(width, height)); },
        memoryLimit / 4);
    if (!wanted)
      continue;
    const DetailPlan& plan = *wanted;
    BrickCache cache(source, detailCacheBudget(*source, memoryLimit / 4));
    scene.datasets[d].data = readDetail(cache, plan, DetailLike(data), 0, progress);
    const Extent e = plan.box.extent();
    done.push_back(std::filesystem::path(ds.paths[0]).filename().string() + ": level " +
                   std::to_string(plan.level) + (plan.whole ? "" : ", the part in view") + ", " +
                   std::to_string(e.x) + " × " + std::to_string(e.y) + " × " + std::to_string(e.z));
  }
  return done;
}

}  // namespace fluxel

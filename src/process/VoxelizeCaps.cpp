// Where the caps of a mesh's holes could change a mask, and the decision
// there (process/Voxelize.h). A cap of area A subtends at most A / d² at a
// point d from it, so |w_cap| <= A / (4π d²): every cap is bounded per block
// of bricks, then per brick, then per voxel, and only where the bounds of all
// caps together reach 0.5 (the distance of the integer W from the
// threshold) are the caps near a voxel taken exactly.
#include "process/VoxelizeCaps.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include "core/Error.h"
#include "core/Parallel.h"
#include "process/VoxelizeMath.h"

namespace fluxel::voxelize_detail {

namespace {

constexpr double kFourPi = 4.0 * std::numbers::pi;
// Caps farther from a block than the reach at which all of them together
// would add kFarRest are not looked at. A cap whose bound over a block is
// below kBlockShare joins the block's rest,
// the largest of those moving back while the rest exceeds kBlockRest; over a
// brick likewise; over a voxel, a cap bounded below kVoxelShare is not
// evaluated unless the decision needs it.
constexpr double kFarRest = 0.02;
constexpr double kBlockShare = 0.01, kBlockRest = 0.15;
constexpr double kBrickShare = 0.03, kBrickRest = 0.25;
constexpr double kVoxelShare = 0.03;
constexpr double kTolerance = 1e-9;
// Bricks about this many of the finest voxel sides across, blocks of 4³
// bricks.
constexpr double kBrickSides = 8.0;
constexpr std::size_t kBlock = 4;

// The bound of a patch of area `area` at distance at least `d` (less the
// reach `extra` of the points it stands for), at most 1/2 (a flat
// triangle), a little more for rounding.
double areaBound(double area, double d, double extra) {
  const double gap = d - extra;
  if (gap <= 0.0)
    return 0.5;
  return std::min(0.5, area / (kFourPi * gap * gap)) * (1.0 + 1e-6);
}

// The world ball about the voxel centres [lo, hi] (inclusive).
void boxBall(const glm::dmat4& m, glm::dvec3 lo, glm::dvec3 hi, glm::dvec3& centre,
             double& radius) {
  centre = glm::dvec3(m * glm::dvec4(0.5 * (lo + hi), 1.0));
  radius = 0.0;
  for (int corner = 0; corner < 8; ++corner) {
    const glm::dvec3 q((corner & 1) ? hi.x : lo.x, (corner & 2) ? hi.y : lo.y,
                       (corner & 4) ? hi.z : lo.z);
    radius = std::max(radius, glm::length(glm::dvec3(m * glm::dvec4(q, 1.0)) - centre));
  }
  radius = radius * (1.0 + 1e-9) + 1e-12;
}

// Moves the largest bounds of `rested` into `taken` while their sum exceeds
// `limit`; returns the sum left.
double keepRestBelow(std::vector<std::pair<double, std::uint32_t>>& rested, double rest,
                     double limit, std::vector<std::uint32_t>& taken) {
  if (rest <= limit)
    return rest;
  // A heap: usually a few of the largest are enough.
  std::make_heap(rested.begin(), rested.end());
  std::size_t n = rested.size();
  while (rest > limit && n > 0) {
    std::pop_heap(rested.begin(), rested.begin() + static_cast<std::ptrdiff_t>(n));
    --n;
    rest -= rested[n].first;
    taken.push_back(rested[n].second);
  }
  // The ones taken, largest first, at the front (their bounds are read there).
  std::reverse(rested.begin() + static_cast<std::ptrdiff_t>(n), rested.end());
  std::rotate(rested.begin(), rested.begin() + static_cast<std::ptrdiff_t>(n), rested.end());
  return std::max(rest, 0.0);
}

}  // namespace

CapField::CapField(const MeshInsideTest& test, const glm::dmat4& meshToWorld, const VoxelGrid& grid,
                   TaskSpan task)
    : voxelToWorld_(grid.voxelToWorld), extent_(grid.extent) {
  const auto& positions = test.positions();
  auto world = [&](std::uint32_t v) {
    return glm::dvec3(meshToWorld * glm::dvec4(positions[v], 1.0));
  };
  for (const MeshInsideTest::Cap& cap : test.caps()) {
    Cap placed;
    placed.first = static_cast<std::uint32_t>(triangles_.size());
    placed.count = cap.triangleCount;
    glm::dvec3 sum(0.0);
    for (std::uint32_t t = 0; t < cap.triangleCount; ++t) {
      const auto& tri = test.triangles()[cap.firstTriangle + t];
      Triangle w{world(tri[0]), world(tri[1]), world(tri[2]), glm::dvec3(0.0), 0.0};
      const glm::dvec3 n = glm::cross(w.b - w.a, w.c - w.a);
      const double length = glm::length(n);
      w.area = 0.5 * length * (1.0 + 1e-9);
      if (length > 0.0)
        w.normal = n / length;
      placed.area += w.area;
      sum += w.a + w.b + w.c;
      triangles_.push_back(w);
    }
    placed.centre = sum / (3.0 * cap.triangleCount);
    for (std::uint32_t t = placed.first; t < placed.first + placed.count; ++t) {
      for (const glm::dvec3& q : {triangles_[t].a, triangles_[t].b, triangles_[t].c})
        placed.radius = std::max(placed.radius, glm::length(q - placed.centre));
    }
    placed.radius = placed.radius * (1.0 + 1e-9) + 1e-12;
    caps_.push_back(placed);
  }
  if (caps_.empty())
    return;
  if (caps_.size() >= 0xffffffffu)
    throw Error(ErrorCode::TooLarge, "mask: too many holes");

  // The caps by their centres in a grid of cells about half the reach
  // beyond which all caps together add at most kFarRest.
  double totalArea = 0.0;
  glm::dvec3 lo(1e300), hi(-1e300);
  for (const Cap& cap : caps_) {
    totalArea += cap.area;
    maxRadius_ = std::max(maxRadius_, cap.radius);
    lo = glm::min(lo, cap.centre);
    hi = glm::max(hi, cap.centre);
  }
  farReach_ = std::sqrt(totalArea / (kFourPi * kFarRest)) * (1.0 + 1e-9);
  farRest_ = farReach_ > 0.0 ? totalArea / (kFourPi * farReach_ * farReach_) * (1.0 + 1e-6) : 0.0;
  const double span = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
  cellSide_ = std::max({0.5 * farReach_, span / 64.0, 1e-9});
  gridOrigin_ = lo;
  std::size_t cellCount = 1;
  for (int a = 0; a < 3; ++a) {
    cells_[a] = static_cast<std::size_t>(std::floor((hi[a] - lo[a]) / cellSide_)) + 1;
    cellCount *= cells_[a];
  }
  cellStart_.assign(cellCount + 1, 0);
  std::vector<std::uint32_t> cellOf(caps_.size());
  for (std::size_t c = 0; c < caps_.size(); ++c) {
    std::size_t q[3];
    for (int a = 0; a < 3; ++a) {
      q[a] =
          std::min(cells_[a] - 1, static_cast<std::size_t>(std::max(
                                      0.0, std::floor((caps_[c].centre[a] - lo[a]) / cellSide_))));
    }
    cellOf[c] = static_cast<std::uint32_t>((q[2] * cells_[1] + q[1]) * cells_[0] + q[0]);
    ++cellStart_[cellOf[c] + 1];
  }
  for (std::size_t cell = 0; cell < cellCount; ++cell)
    cellStart_[cell + 1] += cellStart_[cell];
  cellCaps_.resize(caps_.size());
  {
    std::vector<std::uint32_t> fill(cellStart_.begin(), cellStart_.end() - 1);
    for (std::size_t c = 0; c < caps_.size(); ++c)
      cellCaps_[fill[cellOf[c]]++] = static_cast<std::uint32_t>(c);
  }

  // Bricks of about equal world size along every axis.
  double finest = 1e300;
  double side[3];
  for (int a = 0; a < 3; ++a) {
    side[a] = glm::length(glm::dvec3(voxelToWorld_[a]));
    finest = std::min(finest, side[a]);
  }
  const std::size_t n[3] = {extent_.x, extent_.y, extent_.z};
  for (int a = 0; a < 3; ++a) {
    size_[a] = static_cast<std::size_t>(
        std::clamp(std::round(kBrickSides * finest / side[a]), 1.0, kBrickSides));
    count_[a] = (n[a] + size_[a] - 1) / size_[a];
    blocks_[a] = (count_[a] + kBlock - 1) / kBlock;
  }
  const std::size_t bricks = count_[0] * count_[1] * count_[2];
  const std::size_t blocks = blocks_[0] * blocks_[1] * blocks_[2];
  nearBegin_.assign(bricks, 0);
  nearEnd_.assign(bricks, 0);
  brickRest_.assign(bricks, 0.0);
  candidateBegin_.assign(blocks, 0);
  candidateEnd_.assign(blocks, 0);
  blockRest_.assign(blocks, 0.0);

  // Each block's list: its candidates, then its bricks' near caps, with
  // offsets into it; then all lists in one array, the offsets made global.
  std::vector<std::vector<std::uint32_t>> lists(blocks);
  TaskSteps steps(task, blocks);
  parallelFor(0, blocks, 0, [&](std::size_t b) {
    steps.begin();
    buildBlock(b, lists);
    steps.finish();
  });
  std::vector<std::uint32_t> base(blocks, 0);
  std::size_t total = 0;
  for (std::size_t b = 0; b < blocks; ++b) {
    base[b] = static_cast<std::uint32_t>(total);
    total += lists[b].size();
    if (total >= 0xffffffffu)
      throw Error(ErrorCode::TooLarge, "mask: too many holes near too many voxels");
  }
  near_.reserve(total);
  for (std::size_t b = 0; b < blocks; ++b) {
    near_.insert(near_.end(), lists[b].begin(), lists[b].end());
    lists[b] = {};
    candidateBegin_[b] += base[b];
    candidateEnd_[b] += base[b];
  }
  for (std::size_t z = 0; z < count_[2]; ++z) {
    for (std::size_t y = 0; y < count_[1]; ++y) {
      for (std::size_t x = 0; x < count_[0]; ++x) {
        const std::size_t b = ((z / kBlock) * blocks_[1] + y / kBlock) * blocks_[0] + x / kBlock;
        const std::size_t i = (z * count_[1] + y) * count_[0] + x;
        nearBegin_[i] += base[b];
        nearEnd_[i] += base[b];
      }
    }
  }
}

void CapField::buildBlock(std::size_t block, std::vector<std::vector<std::uint32_t>>& lists) {
  const std::size_t bx = block % blocks_[0], by = (block / blocks_[0]) % blocks_[1],
                    bz = block / (blocks_[0] * blocks_[1]);
  const std::size_t n[3] = {extent_.x, extent_.y, extent_.z};
  const std::size_t at[3] = {bx, by, bz};
  // The block's bricks, and its voxel centres.
  std::size_t first[3], last[3];
  glm::dvec3 lo, hi;
  for (int a = 0; a < 3; ++a) {
    first[a] = at[a] * kBlock;
    last[a] = std::min(count_[a], first[a] + kBlock) - 1;
    lo[a] = static_cast<double>(first[a] * size_[a]);
    hi[a] = static_cast<double>(std::min(n[a], (last[a] + 1) * size_[a]) - 1);
  }
  glm::dvec3 centre;
  double radius = 0.0;
  boxBall(voxelToWorld_, lo, hi, centre, radius);
  std::vector<std::uint32_t> candidates;
  std::vector<std::pair<double, std::uint32_t>> rested;
  // The caps of the grid cells within reach one by one; those beyond are
  // at least farReach_ away and add at most farRest_ together.
  double rest = farRest_, total = farRest_;
  const double reach = farReach_ + radius + maxRadius_;
  std::size_t cellFrom[3], cellTo[3];
  for (int a = 0; a < 3; ++a) {
    cellFrom[a] = static_cast<std::size_t>(
        std::clamp(std::floor((centre[a] - reach - gridOrigin_[a]) / cellSide_), 0.0,
                   static_cast<double>(cells_[a] - 1)));
    cellTo[a] = static_cast<std::size_t>(
        std::clamp(std::floor((centre[a] + reach - gridOrigin_[a]) / cellSide_), 0.0,
                   static_cast<double>(cells_[a] - 1)));
  }
  for (std::size_t z = cellFrom[2]; z <= cellTo[2]; ++z) {
    for (std::size_t y = cellFrom[1]; y <= cellTo[1]; ++y) {
      for (std::size_t x = cellFrom[0]; x <= cellTo[0]; ++x) {
        const std::size_t cell = (z * cells_[1] + y) * cells_[0] + x;
        for (std::uint32_t m = cellStart_[cell]; m < cellStart_[cell + 1]; ++m) {
          const std::uint32_t c = cellCaps_[m];
          if (glm::length(caps_[c].centre - centre) > reach)
            continue;
          double bound = sphereBound(c, centre, radius);
          if (bound > kBlockShare)
            bound = tightBound(c, centre, radius);
          total += bound;
          if (bound > kBlockShare) {
            candidates.push_back(c);
          } else if (bound > 0.0) {
            rest += bound;
            rested.emplace_back(bound, c);
          }
        }
      }
    }
  }
  // Where all caps together stay below 1/2 in the whole block, the integer
  // W decides every voxel of it.
  if (total < 0.5)
    return;
  rest = keepRestBelow(rested, rest, kBlockRest, candidates);
  blockRest_[block] = rest;
  // The list of this block: its candidates, then each brick's near caps.
  std::vector<std::uint32_t>& list = lists[block];
  list = candidates;
  candidateBegin_[block] = 0;
  candidateEnd_[block] = static_cast<std::uint32_t>(candidates.size());
  std::vector<std::uint32_t> near;
  std::vector<double> nearBounds;
  for (std::size_t z = first[2]; z <= last[2]; ++z) {
    for (std::size_t y = first[1]; y <= last[1]; ++y) {
      for (std::size_t x = first[0]; x <= last[0]; ++x) {
        const std::size_t b[3] = {x, y, z};
        glm::dvec3 blo, bhi;
        for (int a = 0; a < 3; ++a) {
          blo[a] = static_cast<double>(b[a] * size_[a]);
          bhi[a] = static_cast<double>(std::min(n[a], (b[a] + 1) * size_[a]) - 1);
        }
        glm::dvec3 bc;
        double br = 0.0;
        boxBall(voxelToWorld_, blo, bhi, bc, br);
        near.clear();
        rested.clear();
        double brickRest = rest;
        double nearTotal = 0.0;
        for (std::uint32_t c : candidates) {
          double bound = sphereBound(c, bc, br);
          if (bound > kBrickShare)
            bound = tightBound(c, bc, br);
          if (bound > kBrickShare) {
            near.push_back(c);
            nearTotal += bound;
          } else if (bound > 0.0) {
            brickRest += bound;
            rested.emplace_back(bound, c);
          }
        }
        const std::size_t taken = near.size();
        brickRest = keepRestBelow(rested, brickRest, kBrickRest, near);
        for (std::size_t t = taken; t < near.size(); ++t)
          nearTotal += rested[t - taken].first;
        const std::size_t i = (z * count_[1] + y) * count_[0] + x;
        brickRest_[i] = brickRest;
        // Where all caps together stay below 1/2, the integer W decides.
        if (nearTotal + brickRest < 0.5)
          near.clear();
        nearBegin_[i] = static_cast<std::uint32_t>(list.size());
        list.insert(list.end(), near.begin(), near.end());
        nearEnd_[i] = static_cast<std::uint32_t>(list.size());
      }
    }
  }
}

double CapField::sphereBound(std::size_t c, const glm::dvec3& p, double extra) const {
  const Cap& cap = caps_[c];
  return std::min(areaBound(cap.area, glm::length(p - cap.centre) - cap.radius, extra),
                  0.5 * cap.count);
}

// Per triangle: its distance is at least that of its plane and that of the
// cap's ball.
double CapField::tightBound(std::size_t c, const glm::dvec3& p, double extra) const {
  const Cap& cap = caps_[c];
  const double ball = glm::length(p - cap.centre) - cap.radius;
  double sum = 0.0;
  for (std::uint32_t t = cap.first; t < cap.first + cap.count; ++t) {
    const Triangle& tri = triangles_[t];
    const double plane = std::abs(glm::dot(tri.normal, p - tri.a)) * (1.0 - 1e-9);
    sum += areaBound(tri.area, std::max(ball, plane), extra);
  }
  return sum;
}

double CapField::winding(std::size_t c, const glm::dvec3& p) const {
  const Cap& cap = caps_[c];
  double sum = 0.0;
  for (std::uint32_t t = cap.first; t < cap.first + cap.count; ++t) {
    const Triangle& tri = triangles_[t];
    sum += solidAngle(tri.a - p, tri.b - p, tri.c - p);
  }
  return sum / kFourPi;
}

// w = W - (the caps of `list` near p, exactly) with a margin of `margin`
// plus the bounds of those of them farther than `share` allows.
void CapField::accumulate(const glm::dvec3& p, const std::uint32_t* list, std::size_t count,
                          double share, double& w, double& margin) const {
  for (std::size_t n = 0; n < count; ++n) {
    const std::size_t c = list ? list[n] : n;
    double bound = sphereBound(c, p, 0.0);
    if (bound > share)
      bound = tightBound(c, p, 0.0);
    if (bound <= share) {
      margin += bound;
    } else {
      w -= winding(c, p);
    }
  }
}

bool CapField::inside(int W, std::size_t i, std::size_t j, std::size_t k, std::size_t brick) const {
  const glm::dvec3 p =
      glm::dvec3(voxelToWorld_ * glm::dvec4(static_cast<double>(i), static_cast<double>(j),
                                            static_cast<double>(k), 1.0));
  bool in = false;
  auto decided = [&in](double w, double margin) {
    if (std::abs(w) >= 0.5 + margin + kTolerance) {
      in = true;
      return true;
    }
    if (std::abs(w) < 0.5 - margin - kTolerance) {
      in = false;
      return true;
    }
    return false;
  };
  // The brick's near caps, those far from p by their bounds; then all of
  // them exactly; then the block's candidates; then every cap, the far ones
  // by their bounds; then every cap exactly.
  const std::uint32_t* near = near_.data() + nearBegin_[brick];
  const std::size_t nearCount = nearEnd_[brick] - nearBegin_[brick];
  // First the bounds alone: where all caps together stay below 1/2, W
  // decides.
  thread_local std::vector<double> bounds;
  bounds.resize(nearCount);
  double total = brickRest_[brick];
  for (std::size_t n = 0; n < nearCount; ++n) {
    double bound = sphereBound(near[n], p, 0.0);
    if (bound > kVoxelShare)
      bound = tightBound(near[n], p, 0.0);
    bounds[n] = bound;
    total += bound;
  }
  if (total < 0.5 - kTolerance)
    return W != 0;
  double w = W, margin = brickRest_[brick];
  for (std::size_t n = 0; n < nearCount; ++n) {
    if (bounds[n] <= kVoxelShare) {
      margin += bounds[n];
    } else {
      w -= winding(near[n], p);
    }
  }
  if (decided(w, margin))
    return in;
  w = W;
  margin = brickRest_[brick];
  accumulate(p, near, nearCount, 0.0, w, margin);
  if (decided(w, margin))
    return in;
  const std::size_t block =
      ((k / size_[2] / kBlock) * blocks_[1] + j / size_[1] / kBlock) * blocks_[0] +
      i / size_[0] / kBlock;
  w = W;
  margin = blockRest_[block];
  accumulate(p, near_.data() + candidateBegin_[block],
             candidateEnd_[block] - candidateBegin_[block], kBrickShare, w, margin);
  if (decided(w, margin))
    return in;
  w = W;
  margin = 0.0;
  accumulate(p, nullptr, caps_.size(), kBlockShare * 0.1, w, margin);
  if (decided(w, margin))
    return in;
  w = W;
  margin = 0.0;
  accumulate(p, nullptr, caps_.size(), 0.0, w, margin);
  return std::abs(w) >= 0.5 - kTolerance;
}

}  // namespace fluxel::voxelize_detail

// Multiscale OME-Zarr from a series read slab by slab.
//
// The series is read a level-0 chunk's depth at a time, the next slab read
// on another thread while this one is written. Each level keeps a buffer of
// at most one chunk's depth of planes for the chunks not yet full, and,
// where it halves z, one plane awaiting its pair; a slab passes down the
// levels as it comes, each level made from the one before. Memory is then
// about two and a half level-0 slabs (1.75 without reading ahead),
// whatever the depth of the series.

#include "scene/Pyramid.h"

#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <cstring>
#include <future>
#include <limits>
#include <memory>

#include "core/Error.h"
#include "io/MemoryBudget.h"
#include "render/DefaultSettings.h"

namespace fluxel {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t kMaxLevels = 32;
constexpr std::uint64_t kMaxChunk = 4096;

// The planes [from, from + count) of a volume, as a volume.
Volume planesOf(const Volume& v, std::size_t from, std::size_t count) {
  const Extent e = v.extent();
  Volume part = Volume::allocate(v.type(), {e.x, e.y, count});
  part.setSpacing(v.spacing());
  part.setUnit(v.unit());
  const std::size_t plane = e.x * e.y * bytesPerVoxel(v.type());
  std::memcpy(part.bytes().data(), v.bytes().data() + from * plane, count * plane);
  return part;
}

// Two volumes of one x and y, one after the other along z.
Volume stacked(const Volume& a, const Volume& b) {
  const Extent e = a.extent();
  Volume both = Volume::allocate(a.type(), {e.x, e.y, e.z + b.extent().z});
  both.setSpacing(a.spacing());
  both.setUnit(a.unit());
  std::memcpy(both.bytes().data(), a.bytes().data(), a.byteSize());
  std::memcpy(both.bytes().data() + a.byteSize(), b.bytes().data(), b.byteSize());
  return both;
}

// One level being written: its array, the planes of chunks not yet full
// (per channel), and the plane held back for its pair.
struct LevelState {
  PyramidLevel level;
  std::unique_ptr<zarr::ArrayWriter> array;
  std::uint64_t chunkDepth = 1;
  std::vector<Volume> pending;
  std::uint64_t pendingPlanes = 0;
  std::uint64_t written = 0;  // planes of this time point written
  std::vector<Volume> carry;
};

class Cascade {
 public:
  Cascade(std::vector<LevelState>& levels, bool timeAxis, Reduction reduction, unsigned threads)
      : levels_(levels), timeAxis_(timeAxis), reduction_(reduction), threads_(threads) {}

  void startFrame(std::size_t frame) {
    frame_ = frame;
    for (LevelState& l : levels_) {
      l.pendingPlanes = 0;
      l.written = 0;
      l.carry.clear();
    }
  }

  // Passes planes (one volume per channel) into level `index` and down the
  // levels below it; `last`: they end the time point.
  void push(std::size_t index, std::vector<Volume> planes, bool last) {
    store(index, planes, last);
    if (index + 1 >= levels_.size())
      return;
    LevelState& next = levels_[index + 1];
    if (next.level.halvedZ) {
      if (!next.carry.empty()) {
        for (std::size_t c = 0; c < planes.size(); ++c)
          planes[c] = stacked(next.carry[c], planes[c]);
        next.carry.clear();
      }
      const std::size_t n = planes.front().extent().z;
      if (n % 2 == 1 && !last) {
        for (Volume& v : planes)
          next.carry.push_back(planesOf(v, n - 1, 1));
        if (n == 1)
          return;
        for (Volume& v : planes)
          v = planesOf(v, 0, n - 1);
      }
    }
    std::vector<Volume> reduced;
    for (const Volume& v : planes)
      reduced.push_back(downsample(v, reduction_, next.level.halvedZ, threads_));
    planes.clear();
    push(index + 1, std::move(reduced), last);
  }

  std::uint64_t bytesOut() const { return bytesOut_; }

 private:
  std::vector<std::uint64_t> leading(std::size_t channel) const {
    if (timeAxis_)
      return {frame_, channel};
    return {channel};
  }

  void write(LevelState& l, std::size_t channel, const std::byte* voxels, std::uint64_t planes) {
    bytesOut_ += l.array->writeSlab(leading(channel), l.written, voxels, planes, threads_);
  }

  // Writes what fills chunks; keeps the rest for the next planes.
  void store(std::size_t index, const std::vector<Volume>& planes, bool last) {
    LevelState& l = levels_[index];
    const Extent e = l.level.extent;
    const std::uint64_t n = planes.front().extent().z, depth = l.chunkDepth;
    const std::size_t planeBytes = e.x * e.y * bytesPerVoxel(planes.front().type());
    std::uint64_t used = 0;
    if (l.pendingPlanes > 0) {
      used = std::min(depth - l.pendingPlanes, n);
      for (std::size_t c = 0; c < planes.size(); ++c)
        std::memcpy(l.pending[c].bytes().data() + l.pendingPlanes * planeBytes,
                    planes[c].bytes().data(), used * planeBytes);
      l.pendingPlanes += used;
      if (l.pendingPlanes == depth || (last && used == n)) {
        for (std::size_t c = 0; c < planes.size(); ++c)
          write(l, c, l.pending[c].bytes().data(), l.pendingPlanes);
        l.written += l.pendingPlanes;
        l.pendingPlanes = 0;
      }
    }
    const std::uint64_t direct = last ? n - used : (n - used) / depth * depth;
    if (direct > 0) {
      for (std::size_t c = 0; c < planes.size(); ++c)
        write(l, c, planes[c].bytes().data() + used * planeBytes, direct);
      l.written += direct;
      used += direct;
    }
    if (used < n) {
      if (l.pending.empty()) {
        for (const Volume& v : planes)
          l.pending.push_back(Volume::allocate(v.type(), {e.x, e.y, depth}));
      }
      for (std::size_t c = 0; c < planes.size(); ++c)
        std::memcpy(l.pending[c].bytes().data(), planes[c].bytes().data() + used * planeBytes,
                    (n - used) * planeBytes);
      l.pendingPlanes = n - used;
    }
    if (last && l.written != e.z)
      throw Error(ErrorCode::Inconsistent, l.array->folder(),
                  "level made " + std::to_string(l.written) + " planes of " + std::to_string(e.z));
  }

  std::vector<LevelState>& levels_;
  bool timeAxis_;
  Reduction reduction_;
  unsigned threads_;
  std::uint64_t frame_ = 0;
  std::uint64_t bytesOut_ = 0;
};

glm::dvec2 typeLimits(VoxelType type) {
  switch (type) {
    case VoxelType::UInt8:
      return {0.0, 255.0};
    case VoxelType::UInt16:
      return {0.0, 65535.0};
    case VoxelType::Float32:
      return {0.0, 1.0};
  }
  return {0.0, 1.0};
}

void checkSlab(const SlabSeries& series, const std::vector<Volume>& slab, std::size_t planes) {
  const FrameShape& s = series.shape;
  bool ok = slab.size() == s.channels;
  for (const Volume& v : slab)
    ok = ok && v.type() == s.type && v.extent().x == s.extent.x && v.extent().y == s.extent.y &&
         v.extent().z == planes;
  if (!ok)
    throw Error(ErrorCode::Inconsistent, series.source,
                "a slab read does not have the series' channels, type or size");
}

// Whether the next slab is read while one is written, from what a slab of
// `depth` planes takes; Error(TooLarge) where even one slab at a time does
// not fit the memory limit.
bool readAheadFits(const SlabSeries& series, std::uint64_t depth, const PyramidOptions& options) {
  const FrameShape& s = series.shape;
  const double plane = static_cast<double>(s.extent.x) * static_cast<double>(s.extent.y) *
                       static_cast<double>(s.channels) * static_cast<double>(bytesPerVoxel(s.type));
  const double slab = plane * static_cast<double>(std::min<std::uint64_t>(depth, s.extent.z));
  std::size_t limit = options.memoryLimit ? options.memoryLimit : defaultMemoryLimit();
  std::string limitedBy = "the memory limit";
  if (limit == 0) {
    const MemoryAvailable available = memoryAvailable();
    limit = available.bytes;
    limitedBy = humanBytes(static_cast<double>(limit)) + " " + available.limitedBy;
  } else {
    limitedBy += " of " + humanBytes(static_cast<double>(limit));
  }
  // The slab being written (with what the levels below make of it and the
  // chunks being compressed), and the next one read meanwhile.
  constexpr double kWriting = 1.75, kReadingAhead = 2.5;
  if (slab * kWriting > static_cast<double>(limit)) {
    const auto fits = static_cast<std::uint64_t>(static_cast<double>(limit) / (kWriting * plane));
    std::uint64_t shallower = 1;
    while (shallower * 2 <= fits)
      shallower *= 2;
    throw Error(ErrorCode::TooLarge, series.source,
                "written a chunk's depth at a time, " + std::to_string(depth) + " planes of " +
                    std::to_string(s.extent.x) + " × " + std::to_string(s.extent.y) + " × " +
                    std::to_string(s.channels) + " channels take " + humanBytes(slab) + ", about " +
                    humanBytes(slab * kWriting) + " while written: more than " + limitedBy +
                    (fits >= 1 ? "; chunks " + std::to_string(shallower) +
                                     " planes deep would fit (--chunks " +
                                     std::to_string(shallower) + ",Y,X)"
                               : ""));
  }
  return slab * kReadingAhead <= 0.5 * static_cast<double>(limit);
}

}  // namespace

std::vector<PyramidLevel> planPyramid(const Extent& extent, const glm::dvec3& spacing,
                                      const PyramidOptions& options) {
  std::vector<PyramidLevel> levels{{extent, spacing, false}};
  const std::size_t wanted = options.levels.value_or(kMaxLevels);
  while (levels.size() < std::min(wanted, kMaxLevels)) {
    const PyramidLevel& l = levels.back();
    const Extent e = l.extent;
    if (!options.levels && e.x <= options.chunks[2] && e.y <= options.chunks[1])
      break;
    if (e.x == 1 && e.y == 1 && e.z == 1)
      break;
    const bool halveZ = e.z > 1 && l.spacing.z <= std::max(l.spacing.x, l.spacing.y) * (1 + 1e-9);
    auto half = [](std::size_t n) { return (n + 1) / 2; };
    const Extent next{half(e.x), half(e.y), halveZ ? half(e.z) : e.z};
    // Exactly 2 (1 along z unhalved): voxel i of the next level covers voxels
    // 2i and 2i + 1 of this one, so its centre lies where theirs meet; the
    // last voxel of an odd axis reaches half a voxel past the data.
    const glm::dvec3 grow(2.0, 2.0, halveZ ? 2.0 : 1.0);
    levels.push_back({next, l.spacing * grow, halveZ});
  }
  return levels;
}

PyramidReport writePyramid(const SlabSeries& series, const fs::path& out,
                           const PyramidOptions& options, TaskSpan task) {
  const auto start = std::chrono::steady_clock::now();
  for (std::uint64_t c : options.chunks) {
    if (c == 0 || c > kMaxChunk)
      throw Error(ErrorCode::InvalidArgument, out,
                  "a chunk's size must be 1 to " + std::to_string(kMaxChunk) + " voxels");
  }
  if (options.levels && (*options.levels == 0 || *options.levels > kMaxLevels))
    throw Error(ErrorCode::InvalidArgument, out,
                "the levels must be 1 to " + std::to_string(kMaxLevels));
  const FrameShape& shape = series.shape;
  if (shape.extent.voxelCount() == 0 || shape.channels == 0 || series.frames == 0)
    throw Error(ErrorCode::InvalidArgument, series.source, "the series is empty");
  std::error_code ec;
  if (fs::exists(out, ec) && !options.overwrite)
    throw Error(ErrorCode::WriteFailed, out, "already exists (--overwrite replaces it)");

  PyramidReport report;
  report.readAhead = readAheadFits(series, options.chunks[0], options);
  report.levels = planPyramid(shape.extent, shape.spacing, options);
  const bool timeAxis = series.frames > 1;
  const fs::path partial = out.parent_path() / (out.filename().string() + ".partial");
  fs::remove_all(partial, ec);
  try {
    std::vector<LevelState> levels;
    zarr::NgffImage image;
    image.timeAxis = timeAxis;
    image.unit = shape.unit;
    image.downsampling = options.reduction == Reduction::Mode ? "mode" : "mean";
    for (std::size_t i = 0; i < report.levels.size(); ++i) {
      const PyramidLevel& pl = report.levels[i];
      const Extent e = pl.extent;
      std::vector<std::uint64_t> dims{shape.channels, e.z, e.y, e.x};
      std::vector<std::uint64_t> chunks{1, std::min<std::uint64_t>(options.chunks[0], e.z),
                                        std::min<std::uint64_t>(options.chunks[1], e.y),
                                        std::min<std::uint64_t>(options.chunks[2], e.x)};
      if (timeAxis) {
        dims.insert(dims.begin(), series.frames);
        chunks.insert(chunks.begin(), 1);
      }
      LevelState state;
      state.level = pl;
      state.chunkDepth = chunks[chunks.size() - 3];
      state.array = std::make_unique<zarr::ArrayWriter>(partial / std::to_string(i), dims, chunks,
                                                        shape.type, options.codec);
      levels.push_back(std::move(state));
      image.paths.push_back(std::to_string(i));
      image.spacing.push_back(pl.spacing);
    }
    const glm::dvec2 limits = typeLimits(shape.type);
    for (std::size_t c = 0; c < shape.channels; ++c) {
      const ChannelInfo info = c < series.channels.size() ? series.channels[c] : ChannelInfo{};
      zarr::NgffChannel ch;
      ch.label = info.name.empty() ? "Channel " + std::to_string(c + 1) : info.name;
      ch.color = info.color.value_or(defaultChannelColor(c, shape.channels));
      ch.window = info.displayRange.value_or(limits);
      ch.limits = limits;
      image.channels.push_back(ch);
    }

    Cascade cascade(levels, timeAxis, options.reduction, options.threads);
    const std::size_t nz = shape.extent.z, depth = levels.front().chunkDepth;
    const std::size_t slabsPerFrame = (nz + depth - 1) / depth;
    const std::size_t totalSlabs = slabsPerFrame * series.frames;
    auto read = [&](std::size_t s) {
      const std::size_t t = s / slabsPerFrame, z0 = (s % slabsPerFrame) * depth;
      const std::size_t z1 = std::min(nz, z0 + depth);
      return std::async(report.readAhead ? std::launch::async : std::launch::deferred,
                        [&series, t, z0, z1] {
                          std::vector<Volume> slab = series.slabs->readSlab(t, z0, z1);
                          checkSlab(series, slab, z1 - z0);
                          return slab;
                        });
    };
    std::future<std::vector<Volume>> next = read(0);
    for (std::size_t s = 0; s < totalSlabs; ++s) {
      task.throwIfCancelled();
      std::vector<Volume> slab = next.get();
      if (s + 1 < totalSlabs)
        next = read(s + 1);
      const std::size_t t = s / slabsPerFrame;
      if (s % slabsPerFrame == 0)
        cascade.startFrame(t);
      for (const Volume& v : slab)
        report.bytesIn += v.byteSize();
      cascade.push(0, std::move(slab), s % slabsPerFrame + 1 == slabsPerFrame);
      task.report(static_cast<double>(s + 1) / static_cast<double>(totalSlabs));
    }
    zarr::writeNgffGroup(partial, image);
    report.bytesOut = cascade.bytesOut();
    if (fs::exists(out, ec)) {
      // --overwrite: the old store goes only once the new one is whole.
      const fs::path old =
          out.parent_path() / (out.filename().string() + ".old-" + std::to_string(::getpid()));
      fs::rename(out, old);
      fs::rename(partial, out);
      fs::remove_all(old, ec);
    } else {
      fs::rename(partial, out);
    }
  } catch (const fs::filesystem_error& e) {
    fs::remove_all(partial, ec);
    throw Error(ErrorCode::WriteFailed, out, e.code().message());
  } catch (...) {
    fs::remove_all(partial, ec);
    throw;
  }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace fluxel

#include "process/MedianFilter.h"

#include <algorithm>
#include <string>
#include <vector>

#include "core/Error.h"
#include "process/MedianKernel.h"
#include "process/ParallelAccumulate.h"

namespace fluxel {

namespace {

using median::KeyOf;

// The median of one output row from its padded neighbour rows, compiled once
// per instruction set, each with vectors of its register width (GCC splits
// wider vectors badly). The selection is the whole cost of the filter, so
// only this loop is specialised.
template <typename T>
using RowKernel = void (*)(const KeyOf<T>* const* taps, std::size_t n, std::size_t nx, T* out);

// The widest vector: rows are padded to a multiple of it.
constexpr std::size_t kMaxVectorBytes = 64;

template <typename T, std::size_t Bytes, std::size_t N>
[[gnu::always_inline]] inline void rowLoopOf(const KeyOf<T>* const* taps, std::size_t n,
                                             std::size_t nx, T* out) {
  constexpr std::size_t lanes = median::Vector<KeyOf<T>, Bytes>::kLanes;
  for (std::size_t x = 0; x < nx; x += lanes) {
    const std::size_t count = std::min(lanes, nx - x);
    if constexpr (N == 0) {
      median::medianOfTaps<T, Bytes>(taps, n, x, count, out + x);
    } else {
      median::medianOfTapsFixed<T, Bytes, N>(taps, x, count, out + x);
    }
  }
}

// The small windows (3×3×1, 5×5×1, 3×3×3) get code for their exact size;
// the large ones, whose values do not fit in registers anyway, share one.
template <typename T, std::size_t Bytes>
[[gnu::always_inline]] inline void rowLoop(const KeyOf<T>* const* taps, std::size_t n,
                                           std::size_t nx, T* out) {
  switch (n) {
    case 9:
      return rowLoopOf<T, Bytes, 9>(taps, n, nx, out);
    case 25:
      return rowLoopOf<T, Bytes, 25>(taps, n, nx, out);
    case 27:
      return rowLoopOf<T, Bytes, 27>(taps, n, nx, out);
    default:
      return rowLoopOf<T, Bytes, 0>(taps, n, nx, out);
  }
}

template <typename T>
void rowBaseline(const KeyOf<T>* const* taps, std::size_t n, std::size_t nx, T* out) {
  rowLoop<T, 16>(taps, n, nx, out);
}

#if defined(__x86_64__)
#define FLUXEL_MEDIAN_X86 1
template <typename T>
__attribute__((target("arch=x86-64-v3"))) void rowAvx2(const KeyOf<T>* const* taps, std::size_t n,
                                                       std::size_t nx, T* out) {
  rowLoop<T, 32>(taps, n, nx, out);
}
template <typename T>
__attribute__((target("arch=x86-64-v4"))) void rowAvx512(const KeyOf<T>* const* taps, std::size_t n,
                                                         std::size_t nx, T* out) {
  rowLoop<T, 64>(taps, n, nx, out);
}
#endif

template <typename T>
RowKernel<T> rowKernel(MedianSimd simd) {
#ifdef FLUXEL_MEDIAN_X86
  if (simd == MedianSimd::Avx512)
    return &rowAvx512<T>;
  if (simd == MedianSimd::Avx2)
    return &rowAvx2<T>;
#endif
  (void)simd;
  return &rowBaseline<T>;
}

// The shape of the neighbourhood.
struct Window {
  std::size_t r = 1, rz = 1;
  std::size_t rows() const { return (2 * r + 1) * (2 * rz + 1); }
  std::size_t taps() const { return rows() * (2 * r + 1); }
};

// Filters whole rows (row = z * ny + y). Each output row first copies the
// input rows of its window, converted to keys and padded in x with the edge
// values, so the kernel needs no bounds checks and reads every neighbour
// with one unaligned load. The copies are one pass per window row over data
// in cache, small against the selection.
template <typename T>
class RowFilter {
 public:
  using Key = KeyOf<T>;
  static constexpr std::size_t kLanes = kMaxVectorBytes / sizeof(Key);

  RowFilter(Extent e, Window w, RowKernel<T> kernel)
      : e_(e),
        w_(w),
        kernel_(kernel),
        width_((e.x + kLanes - 1) / kLanes * kLanes + 2 * w.r),
        padded_(w.rows() * width_),
        taps_(w.taps()) {}

  void run(const T* in, T* out, std::size_t rowBegin, std::size_t rowEnd) {
    // Neighbour (row j, dx) of the voxel at x is padded row j at x + dx. Set
    // here rather than once, as the filter may have moved since.
    for (std::size_t j = 0; j < w_.rows(); ++j) {
      for (std::size_t dx = 0; dx <= 2 * w_.r; ++dx) {
        taps_[j * (2 * w_.r + 1) + dx] = &padded_[j * width_ + dx];
      }
    }
    for (std::size_t row = rowBegin; row < rowEnd; ++row) {
      padWindowRows(in, row % e_.y, row / e_.y);
      kernel_(taps_.data(), taps_.size(), e_.x, out + row * e_.x);
    }
  }

 private:
  static std::size_t clamped(std::size_t i, std::ptrdiff_t d, std::size_t n) {
    const std::ptrdiff_t j = static_cast<std::ptrdiff_t>(i) + d;
    return static_cast<std::size_t>(
        std::clamp<std::ptrdiff_t>(j, 0, static_cast<std::ptrdiff_t>(n) - 1));
  }

  void padWindowRows(const T* in, std::size_t y, std::size_t z) {
    const auto r = static_cast<std::ptrdiff_t>(w_.r), rz = static_cast<std::ptrdiff_t>(w_.rz);
    Key* dst = padded_.data();
    for (std::ptrdiff_t dz = -rz; dz <= rz; ++dz) {
      for (std::ptrdiff_t dy = -r; dy <= r; ++dy, dst += width_) {
        const T* src = in + (clamped(z, dz, e_.z) * e_.y + clamped(y, dy, e_.y)) * e_.x;
        std::fill(dst, dst + w_.r, median::toKey(src[0]));
        median::copyKeys(src, dst + w_.r, e_.x);
        // Past the last voxel: the edge value, and filler for the lanes of
        // the last vector that are computed but not stored.
        std::fill(dst + w_.r + e_.x, dst + width_, median::toKey(src[e_.x - 1]));
      }
    }
  }

  Extent e_;
  Window w_;
  RowKernel<T> kernel_;
  std::size_t width_;
  std::vector<Key> padded_;
  std::vector<const Key*> taps_;
};

template <typename T>
void filterVolume(const Volume& in, Volume& out, Window w, const MedianOptions& options,
                  MedianSimd simd, TaskSpan task) {
  const Extent e = in.extent();
  const std::size_t rows = e.y * e.z;
  // About 64 K voxels a block: well under a millisecond, so a cancel takes
  // effect at once, and enough blocks for a smooth progress bar.
  const std::size_t grain = std::max<std::size_t>(1, 65536 / e.x);
  TaskSteps steps(task, (rows + grain - 1) / grain);
  const T* src = in.voxels<T>().data();
  T* dst = out.voxels<T>().data();
  const RowKernel<T> kernel = rowKernel<T>(simd);
  parallelAccumulate(
      0, rows, grain, options.threads, [&] { return RowFilter<T>(e, w, kernel); },
      [&](RowFilter<T>& filter, std::size_t lo, std::size_t hi) {
        steps.begin();
        filter.run(src, dst, lo, hi);
        steps.finish();
      });
}

Window checkedWindow(const MedianOptions& options) {
  const std::size_t rz = options.zRadius.value_or(options.radius);
  if (options.radius < 1 || options.radius > 2) {
    throw Error(ErrorCode::InvalidArgument,
                "median radius must be 1 (3×3) or 2 (5×5), not " + std::to_string(options.radius));
  }
  if (rz > 2) {
    throw Error(ErrorCode::InvalidArgument,
                "median z radius must be 0, 1 or 2, not " + std::to_string(rz));
  }
  if (options.simd && !simdSupported(*options.simd)) {
    throw Error(ErrorCode::Unsupported, "this CPU cannot run the requested median code path");
  }
  return {options.radius, rz};
}

}  // namespace

bool simdSupported(MedianSimd simd) {
  switch (simd) {
    case MedianSimd::Baseline:
      return true;
#ifdef FLUXEL_MEDIAN_X86
    case MedianSimd::Avx2:
      // The x86-64-v3 and -v4 levels the kernels are compiled for, by their
      // features (compilers differ in which level names they know here).
      return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") &&
             __builtin_cpu_supports("bmi2");
    case MedianSimd::Avx512:
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
             __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl") &&
             __builtin_cpu_supports("avx512cd") && __builtin_cpu_supports("avx2") &&
             __builtin_cpu_supports("fma") && __builtin_cpu_supports("bmi2");
#else
    case MedianSimd::Avx2:
    case MedianSimd::Avx512:
      return false;
#endif
  }
  return false;
}

MedianSimd bestMedianSimd() {
  for (MedianSimd simd : {MedianSimd::Avx512, MedianSimd::Avx2}) {
    if (simdSupported(simd))
      return simd;
  }
  return MedianSimd::Baseline;
}

Volume medianFilter(const Volume& volume, const MedianOptions& options, TaskSpan task) {
  const Window w = checkedWindow(options);
  const MedianSimd simd = options.simd.value_or(bestMedianSimd());
  Volume out = Volume::allocate(volume.type(), volume.extent());
  out.setSpacing(volume.spacing());
  out.setUnit(volume.unit());
  if (volume.voxelCount() > 0) {
    visitVoxelType(volume.type(), [&](auto tag) {
      filterVolume<decltype(tag)>(volume, out, w, options, simd, task);
    });
  }
  task.report(1.0);
  return out;
}

Dataset medianFilter(const Dataset& dataset, const MedianOptions& options,
                     std::optional<std::size_t> channel, TaskSpan task) {
  checkedWindow(options);
  if (channel && *channel >= dataset.channelCount()) {
    throw Error(ErrorCode::InvalidArgument,
                "channel " + std::to_string(*channel) + " does not exist: the dataset has " +
                    std::to_string(dataset.channelCount()) + " (numbered from 0)");
  }
  const std::size_t filtered = (channel ? 1 : dataset.channelCount()) * dataset.frameCount();
  const auto share = [&](std::size_t i) {
    return static_cast<double>(i) / static_cast<double>(filtered);
  };
  Dataset out(dataset.channels(), dataset.frameCount());
  out.setSource(dataset.source());
  out.setReader(dataset.reader());
  std::size_t done = 0;
  for (std::size_t t = 0; t < dataset.frameCount(); ++t) {
    for (std::size_t c = 0; c < dataset.channelCount(); ++c) {
      const Volume& in = dataset.volume(c, t);
      if (channel && c != *channel) {
        out.setVolume(c, t, in.clone());
        continue;
      }
      out.setVolume(c, t, medianFilter(in, options, task.part(share(done), share(done + 1))));
      ++done;
    }
  }
  task.report(1.0);
  return out;
}

}  // namespace fluxel

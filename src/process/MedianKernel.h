#pragma once

// The selection at the heart of the median filter, for MedianFilter.cpp only:
// the median of one neighbourhood for a whole vector of adjacent voxels at
// once, with nothing but elementwise min and max (GCC/Clang vector
// extensions, which compile to SSE2, AVX2, AVX-512 or NEON).
//
// Nothing here passes a vector by value through a function boundary: the
// vector's ABI differs between instruction sets, and the same code is
// compiled for several of them (see MedianFilter.cpp).

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace fluxel::median {

// The largest neighbourhood: 5 × 5 × 5.
constexpr std::size_t kMaxTaps = 125;

// The key the selection orders for each voxel type. uint16 is shifted into
// int16, because SSE2 has signed but no unsigned 16-bit min/max; the shift
// keeps the order, so medians of keys are keys of medians.
template <typename T>
using KeyOf = std::conditional_t<std::is_same_v<T, std::uint16_t>, std::int16_t, T>;

template <typename T>
inline KeyOf<T> toKey(T v) {
  if constexpr (std::is_same_v<T, std::uint16_t>) {
    return static_cast<std::int16_t>(v ^ 0x8000u);
  } else {
    return v;
  }
}

// Converts n values to keys: a plain copy but for uint16, which is flipped 16
// bytes at a time (the scalar loop costs as much as the selection).
template <typename T>
inline void copyKeys(const T* src, KeyOf<T>* dst, std::size_t n) {
  if constexpr (std::is_same_v<T, std::uint16_t>) {
    typedef std::uint16_t Vec __attribute__((vector_size(16)));
    constexpr std::size_t lanes = sizeof(Vec) / sizeof(T);
    std::size_t i = 0;
    for (; i + lanes <= n; i += lanes) {
      Vec v;
      std::memcpy(&v, src + i, sizeof v);
      v ^= static_cast<std::uint16_t>(0x8000u);
      std::memcpy(dst + i, &v, sizeof v);
    }
    for (; i < n; ++i)
      dst[i] = toKey(src[i]);
  } else {
    std::memcpy(dst, src, n * sizeof(T));
  }
}

// `Bytes` bytes of keys: wider than the hardware's registers, the compiler
// splits each operation, which also interleaves independent work.
template <typename Key, std::size_t Bytes>
struct Vector {
  typedef Key type __attribute__((vector_size(Bytes)));
  static constexpr std::size_t kLanes = Bytes / sizeof(Key);
};

// Loads neighbour t of the lanes at x.
#define FLUXEL_MEDIAN_LOAD(dst, t) std::memcpy(&(dst), taps[t] + x, sizeof(Vec))

// One round of the selection below on set[0..size): carries the running
// maximum up and the running minimum down in one pass, writing the other
// size - 2 values back compacted, then takes neighbour t in at the end.
#define FLUXEL_MEDIAN_ROUND(size, t)            \
  do {                                          \
    Vec lo = set[0] < set[1] ? set[0] : set[1]; \
    Vec hi = set[0] < set[1] ? set[1] : set[0]; \
    FLUXEL_MEDIAN_UNROLL                        \
    for (std::size_t i = 2; i < (size); ++i) {  \
      const Vec v = set[i];                     \
      const Vec below = hi < v ? hi : v;        \
      hi = hi < v ? v : hi;                     \
      set[i - 2] = lo < below ? below : lo;     \
      lo = lo < below ? lo : below;             \
    }                                           \
    FLUXEL_MEDIAN_LOAD(set[(size)-2], t);       \
  } while (false)

// The middle of set[0..3), max(min(a, b), min(max(a, b), c)), stored to
// out[0..count) as voxel values.
#define FLUXEL_MEDIAN_STORE()                                             \
  do {                                                                    \
    const Vec low = set[0] < set[1] ? set[0] : set[1];                    \
    const Vec high = set[0] < set[1] ? set[1] : set[0];                   \
    const Vec highMid = high < set[2] ? high : set[2];                    \
    Vec median = low < highMid ? highMid : low;                           \
    if constexpr (std::is_same_v<T, std::uint16_t>) {                     \
      median = median ^ static_cast<KeyOf<T>>(-32768); /* uint16 again */ \
    }                                                                     \
    std::memcpy(out, &median, count * sizeof(T));                         \
  } while (false)

// Writes to out[0..count) the median of the n neighbours (n odd, 9..kMaxTaps)
// of the voxels x..x + count: neighbour t of voxel x + i is taps[t][x + i].
//
// Forgetful selection: of any r + 1 values, where r = (n + 1) / 2 is the
// median's rank, the smallest ranks below the median and the largest above
// it, so both can be dropped without changing the median of what is left.
// Starting from r + 1 values, each round drops the extremes and takes in one
// new neighbour, until three are left, whose middle is the answer. It has no
// branches on the data, so all lanes of a vector go at once.
//
// (Macros rather than functions share the rounds between the two versions
// because a function taking vectors by value would have a different ABI in
// each instruction set it is compiled for.)
template <typename T, std::size_t Bytes>
[[gnu::always_inline]] inline void medianOfTaps(const KeyOf<T>* const* taps, std::size_t n,
                                                std::size_t x, std::size_t count, T* out) {
  using Vec = typename Vector<KeyOf<T>, Bytes>::type;
#define FLUXEL_MEDIAN_UNROLL
  Vec set[(kMaxTaps + 3) / 2];
  const std::size_t first = (n + 3) / 2;
  for (std::size_t t = 0; t < first; ++t)
    FLUXEL_MEDIAN_LOAD(set[t], t);
  for (std::size_t t = first; t < n; ++t)
    FLUXEL_MEDIAN_ROUND(first - (t - first), t);
  FLUXEL_MEDIAN_STORE();
#undef FLUXEL_MEDIAN_UNROLL
}

// The same for a size N known at compile time: the loops unroll and the
// values stay in registers, twice as fast. For the small windows only: the
// code grows with N².
template <typename T, std::size_t Bytes, std::size_t N>
[[gnu::always_inline]] inline void medianOfTapsFixed(const KeyOf<T>* const* taps, std::size_t x,
                                                     std::size_t count, T* out) {
  using Vec = typename Vector<KeyOf<T>, Bytes>::type;
#define FLUXEL_MEDIAN_UNROLL _Pragma("GCC unroll 32")
  Vec set[(N + 3) / 2];
  constexpr std::size_t first = (N + 3) / 2;
  FLUXEL_MEDIAN_UNROLL
  for (std::size_t t = 0; t < first; ++t)
    FLUXEL_MEDIAN_LOAD(set[t], t);
  FLUXEL_MEDIAN_UNROLL
  for (std::size_t t = first; t < N; ++t)
    FLUXEL_MEDIAN_ROUND(first - (t - first), t);
  FLUXEL_MEDIAN_STORE();
#undef FLUXEL_MEDIAN_UNROLL
}

#undef FLUXEL_MEDIAN_LOAD
#undef FLUXEL_MEDIAN_ROUND
#undef FLUXEL_MEDIAN_STORE

}  // namespace fluxel::median

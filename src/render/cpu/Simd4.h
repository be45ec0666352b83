#pragma once

// Four floats processed together: the channels of one march on the CPU ray
// caster, lane c holding channel c. GCC/Clang vector extensions compile to
// SSE/AVX on x86 and NEON on ARM, with no intrinsics to port.
#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <type_traits>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

// Everything here is forced inline, so that it compiles for the instruction
// set of the function using it (see CpuRayCaster's AVX2 variant).
#define FLUXEL_INLINE inline __attribute__((always_inline))

namespace fluxel::simd {

typedef float f4 __attribute__((vector_size(16)));
typedef std::int32_t i4 __attribute__((vector_size(16)));  // lane masks: 0 or -1

// Broadcasts (vector + scalar compiles to one broadcast; an initializer
// list of a variable can compile to a chain of lane inserts).
FLUXEL_INLINE f4 splat(float x) {
  return f4{} + x;
}
FLUXEL_INLINE f4 select(i4 mask, f4 a, f4 b) {
  return mask ? a : b;
}
FLUXEL_INLINE f4 min(f4 a, f4 b) {
  return a < b ? a : b;
}
FLUXEL_INLINE f4 max(f4 a, f4 b) {
  return a > b ? a : b;
}
FLUXEL_INLINE f4 clamp01(f4 x) {
  return min(max(x, splat(0.0f)), splat(1.0f));
}
// Bit k: lane k of the mask is set.
FLUXEL_INLINE unsigned bits(i4 mask) {
#if defined(__SSE2__)
  return static_cast<unsigned>(_mm_movemask_ps(_mm_castsi128_ps(__m128i(mask))));
#else
  return (mask[0] & 1u) | (mask[1] & 2u) | (mask[2] & 4u) | (mask[3] & 8u);
#endif
}
FLUXEL_INLINE bool any(i4 mask) {
  return bits(mask) != 0;
}
FLUXEL_INLINE float sum(f4 x) {
  return (x[0] + x[1]) + (x[2] + x[3]);
}
FLUXEL_INLINE f4 sqrt(f4 x) {
#if defined(__SSE2__)
  return f4(_mm_sqrt_ps(__m128(x)));
#else
  return f4{__builtin_sqrtf(x[0]), __builtin_sqrtf(x[1]), __builtin_sqrtf(x[2]),
            __builtin_sqrtf(x[3])};
#endif
}
// Lane masks from the low four bits of `bits`.
FLUXEL_INLINE i4 laneMask(unsigned bits) {
  const std::int32_t v = static_cast<std::int32_t>(bits);
  return (i4{v, v, v, v} & i4{1, 2, 4, 8}) != 0;
}

// Integers are widened to floats by shuffling in zero bytes (punpck on
// SSE2, pmovzx on AVX2) and converting as 32-bit integers: a plain
// __builtin_convertvector from bytes converts lane by lane through scalar
// registers.
typedef std::uint8_t u8x16 __attribute__((vector_size(16)));
typedef std::uint16_t u16x8 __attribute__((vector_size(16)));

// Eight floats: two four-lane values computed together (AVX on the AVX2
// build, two SSE registers otherwise). Never passed between functions (all
// is inlined), so the ABI of 32-byte vectors without AVX does not matter:
// users compile with -Wno-psabi (src/render/CMakeLists.txt).
typedef float f8 __attribute__((vector_size(32)));
typedef std::int32_t i8 __attribute__((vector_size(32)));

FLUXEL_INLINE f8 join(f4 a, f4 b) {
  return __builtin_shufflevector(a, b, 0, 1, 2, 3, 4, 5, 6, 7);
}
FLUXEL_INLINE f4 low(f8 x) {
  return __builtin_shufflevector(x, x, 0, 1, 2, 3);
}
FLUXEL_INLINE f4 high(f8 x) {
  return __builtin_shufflevector(x, x, 4, 5, 6, 7);
}
FLUXEL_INLINE f8 splat8(float x) {
  return f8{} + x;
}

// Two neighbouring voxels' four channels as eight floats: the first voxel
// in the low half.
FLUXEL_INLINE f8 load8(const std::uint8_t* p) {
  std::int64_t word;
  std::memcpy(&word, p, sizeof word);
  typedef std::int64_t i2 __attribute__((vector_size(16)));
  const i2 packed = {word, 0};
  const u8x16 bytes = std::bit_cast<u8x16>(packed), zero = {};
  typedef std::uint8_t u8x32 __attribute__((vector_size(32)));
  const u8x32 wide =
      __builtin_shufflevector(bytes, zero, 0, 16, 16, 16, 1, 16, 16, 16, 2, 16, 16, 16, 3, 16, 16,
                              16, 4, 16, 16, 16, 5, 16, 16, 16, 6, 16, 16, 16, 7, 16, 16, 16);
  return __builtin_convertvector(std::bit_cast<i8>(wide), f8);
}
FLUXEL_INLINE f8 load8(const std::uint16_t* p) {
  u16x8 halves;
  std::memcpy(&halves, p, sizeof halves);
  const u16x8 zero = {};
  typedef std::uint16_t u16x16 __attribute__((vector_size(32)));
  const u16x16 wide =
      __builtin_shufflevector(halves, zero, 0, 8, 1, 8, 2, 8, 3, 8, 4, 8, 5, 8, 6, 8, 7, 8);
  return __builtin_convertvector(std::bit_cast<i8>(wide), f8);
}
FLUXEL_INLINE f8 load8(const float* p) {
  f8 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// The same loads, for the ray loop compiled for AVX2 only: one
// zero-extending load into a register, where GCC makes a chain of shuffles
// of the shuffle above (Clang makes the one instruction itself). Written as
// instructions, since intrinsics would need every inlined function between
// here and the AVX2 function to be marked for AVX2.
#if defined(__x86_64__) && !defined(__clang__)
template <typename T>
FLUXEL_INLINE f8 load8Avx2(const T* p) {
  if constexpr (std::is_same_v<T, float>) {
    return load8(p);
  } else {
    struct Eight {
      T v[8];
    };
    const Eight& in = *reinterpret_cast<const Eight*>(p);
    i8 wide;
    if constexpr (sizeof(T) == 1)
      asm("vpmovzxbd %1, %0" : "=x"(wide) : "m"(in));
    else
      asm("vpmovzxwd %1, %0" : "=x"(wide) : "m"(in));
    return __builtin_convertvector(wide, f8);
  }
}
#else
template <typename T>
FLUXEL_INLINE f8 load8Avx2(const T* p) {
  return load8(p);
}
#endif

// log2 and exp2 by range reduction and polynomials fitted on the reduced
// ranges (relative error below 2e-6), for pow on [0, 1] bases: the opacity
// correction, gamma and the specular highlight. F is f4 or f8, I its lane
// masks.
template <typename F, typename I = decltype(F{} < F{})>
FLUXEL_INLINE F log2(F x) {  // x > 0, finite
  I bits;
  std::memcpy(&bits, &x, sizeof bits);
  I e = ((bits >> 23) & 0xff) - 127;
  I mbits = (bits & 0x7fffff) | 0x3f800000;
  F m;
  std::memcpy(&m, &mbits, sizeof m);
  // m in [1, 2); fold to [sqrt(1/2), sqrt(2)) so the polynomial stays small.
  const I big = m > 1.41421356f;
  m = big ? m * 0.5f : m;
  e += big & 1;
  const F t = m - 1.0f;
  F p = t * 0.17001604f - 0.26626509f;
  p = p * t + 0.29510991f;
  p = p * t - 0.35965643f;
  p = p * t + 0.48067614f;
  p = p * t - 0.72135814f;
  p = p * t + 1.44269605f;
  return p * t + __builtin_convertvector(e, F);
}

template <typename F, typename I = decltype(F{} < F{})>
FLUXEL_INLINE F exp2(F x) {
  x = x < 126.0f ? x : F{} + 126.0f;
  x = x > -126.0f ? x : F{} - 126.0f;
  const F r = x + 0.5f;
  I n = __builtin_convertvector(r, I);            // truncates toward zero
  n -= (__builtin_convertvector(n, F) > r) & 1;   // floor
  const F f = x - __builtin_convertvector(n, F);  // in [-0.5, 0.5)
  F p = f * 0.00133952854f + 0.00967076787f;
  p = p * f + 0.0555034067f;
  p = p * f + 0.240222117f;
  p = p * f + 0.6931472f;
  p = p * f + 1.00000005f;
  const I scale = (n + 127) << 23;
  F s;
  std::memcpy(&s, &scale, sizeof s);
  return p * s;
}

// x^y for x in [0, 1] and y >= 0, with 0^y = 0 for y > 0 and x^0 = 1.
template <typename F>
FLUXEL_INLINE F pow01(F x, F y) {
  const F r = exp2(y * log2(x > 1e-30f ? x : F{} + 1e-30f));
  return x > 0.0f ? r : (y == 0.0f ? F{} + 1.0f : F{});
}

// Eight-lane counterparts of the four-lane helpers above.
FLUXEL_INLINE f8 min(f8 a, f8 b) {
  return a < b ? a : b;
}
FLUXEL_INLINE f8 clamp01(f8 x) {
  x = x > 0.0f ? x : splat8(0.0f);
  return x < 1.0f ? x : splat8(1.0f);
}
FLUXEL_INLINE f8 sqrt(f8 x) {
  return join(sqrt(low(x)), sqrt(high(x)));
}
FLUXEL_INLINE float sum(f8 x) {
  return sum(low(x) + high(x));
}
FLUXEL_INLINE float minimum(f8 x) {
  const f4 m = min(low(x), high(x));
  return std::min(std::min(m[0], m[1]), std::min(m[2], m[3]));
}
// Lane i: the product of lanes 0 to i - 1 (1 for lane 0).
FLUXEL_INLINE f8 productBefore(f8 x) {
  const f8 one = splat8(1.0f);
  f8 p = x * __builtin_shufflevector(one, x, 0, 8, 9, 10, 11, 12, 13, 14);
  p *= __builtin_shufflevector(one, p, 0, 1, 8, 9, 10, 11, 12, 13);
  p *= __builtin_shufflevector(one, p, 0, 1, 2, 3, 8, 9, 10, 11);
  return __builtin_shufflevector(one, p, 0, 8, 9, 10, 11, 12, 13, 14);
}
// Eight four-lane values turned around: out[k] lane i is in[i] lane k.
FLUXEL_INLINE void transpose(const f4 (&in)[8], f8 (&out)[4]) {
  const f8 r0 = join(in[0], in[4]), r1 = join(in[1], in[5]);
  const f8 r2 = join(in[2], in[6]), r3 = join(in[3], in[7]);
  const f8 t0 = __builtin_shufflevector(r0, r1, 0, 8, 1, 9, 4, 12, 5, 13);
  const f8 t1 = __builtin_shufflevector(r0, r1, 2, 10, 3, 11, 6, 14, 7, 15);
  const f8 t2 = __builtin_shufflevector(r2, r3, 0, 8, 1, 9, 4, 12, 5, 13);
  const f8 t3 = __builtin_shufflevector(r2, r3, 2, 10, 3, 11, 6, 14, 7, 15);
  out[0] = __builtin_shufflevector(t0, t2, 0, 1, 8, 9, 4, 5, 12, 13);
  out[1] = __builtin_shufflevector(t0, t2, 2, 3, 10, 11, 6, 7, 14, 15);
  out[2] = __builtin_shufflevector(t1, t3, 0, 1, 8, 9, 4, 5, 12, 13);
  out[3] = __builtin_shufflevector(t1, t3, 2, 3, 10, 11, 6, 7, 14, 15);
}

// Two pows of eight lanes.
FLUXEL_INLINE void pow01(f8 x1, f8 y1, f8 x2, f8 y2, f8& r1, f8& r2) {
  r1 = pow01(x1, y1);
  r2 = pow01(x2, y2);
}

// Two pows of four lanes at once.
FLUXEL_INLINE void pow01(f4 x1, f4 y1, f4 x2, f4 y2, f4& r1, f4& r2) {
  const f8 r = pow01(join(x1, x2), join(y1, y2));
  r1 = low(r);
  r2 = high(r);
}

}  // namespace fluxel::simd

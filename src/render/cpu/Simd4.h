#pragma once

// Four floats processed together: the channels of one march on the CPU ray
// caster, lane c holding channel c. GCC/Clang vector extensions compile to
// SSE/AVX on x86 and NEON on ARM, with no intrinsics to port.
#include <cstdint>
#include <cstring>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

// Everything here is forced inline, so that it compiles for the instruction
// set of the function using it (see CpuRayCaster's AVX2 variant).
#define FLUXEL_INLINE inline __attribute__((always_inline))

namespace fluxel::simd {

typedef float f4 __attribute__((vector_size(16)));
typedef std::int32_t i4 __attribute__((vector_size(16)));  // lane masks: 0 or -1
typedef std::uint8_t u8x4 __attribute__((vector_size(4)));
typedef std::uint16_t u16x4 __attribute__((vector_size(8)));

FLUXEL_INLINE f4 splat(float x) {
  return f4{x, x, x, x};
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

// One voxel's four channels as floats.
FLUXEL_INLINE f4 load4(const std::uint8_t* p) {
  u8x4 v;
  std::memcpy(&v, p, sizeof v);
  return __builtin_convertvector(v, f4);
}
FLUXEL_INLINE f4 load4(const std::uint16_t* p) {
  u16x4 v;
  std::memcpy(&v, p, sizeof v);
  return __builtin_convertvector(v, f4);
}
FLUXEL_INLINE f4 load4(const float* p) {
  f4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// log2 and exp2 by range reduction and polynomials fitted on the reduced
// ranges (relative error below 2e-6), for pow on [0, 1] bases: the opacity
// correction, gamma and the specular highlight, four lanes at a time.
FLUXEL_INLINE f4 log2(f4 x) {  // x > 0, finite
  i4 bits;
  std::memcpy(&bits, &x, sizeof bits);
  i4 e = ((bits >> 23) & 0xff) - 127;
  i4 mbits = (bits & 0x7fffff) | 0x3f800000;
  f4 m;
  std::memcpy(&m, &mbits, sizeof m);
  // m in [1, 2); fold to [sqrt(1/2), sqrt(2)) so the polynomial stays small.
  const i4 big = m > splat(1.41421356f);
  m = select(big, m * 0.5f, m);
  e += big & 1;
  const f4 t = m - 1.0f;
  f4 p = splat(0.17001604f);
  p = p * t - 0.26626509f;
  p = p * t + 0.29510991f;
  p = p * t - 0.35965643f;
  p = p * t + 0.48067614f;
  p = p * t - 0.72135814f;
  p = p * t + 1.44269605f;
  return p * t + __builtin_convertvector(e, f4);
}

FLUXEL_INLINE f4 exp2(f4 x) {
  x = max(min(x, splat(126.0f)), splat(-126.0f));
  const f4 r = x + 0.5f;
  i4 n = __builtin_convertvector(r, i4);            // truncates toward zero
  n -= (__builtin_convertvector(n, f4) > r) & 1;    // floor
  const f4 f = x - __builtin_convertvector(n, f4);  // in [-0.5, 0.5)
  f4 p = splat(0.00133952854f);
  p = p * f + 0.00967076787f;
  p = p * f + 0.0555034067f;
  p = p * f + 0.240222117f;
  p = p * f + 0.6931472f;
  p = p * f + 1.00000005f;
  const i4 scale = (n + 127) << 23;
  f4 s;
  std::memcpy(&s, &scale, sizeof s);
  return p * s;
}

// x^y for x in [0, 1] and y >= 0, with 0^y = 0 for y > 0 and x^0 = 1.
FLUXEL_INLINE f4 pow01(f4 x, f4 y) {
  const f4 r = exp2(y * log2(max(x, splat(1e-30f))));
  return select(x > splat(0.0f), r, select(y == splat(0.0f), splat(1.0f), splat(0.0f)));
}

}  // namespace fluxel::simd

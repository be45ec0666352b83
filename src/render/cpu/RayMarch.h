#pragma once

// The CPU ray caster's ray loop (RayMarch.cpp) and what it reads: per-march
// constants in SIMD lanes, the frame, and the accumulators of one ray.
#include <array>
#include <cstddef>
#include <cstdint>

#include "core/VoxelType.h"
#include "render/FrameRequest.h"
#include "render/RayGeometry.h"
#include "render/cpu/MarchVolume.h"
#include "render/cpu/Simd4.h"

namespace fluxel::march {

using simd::f4;
using simd::i4;
using simd::splat;
constexpr std::size_t kLanes = MarchVolume::kLanes;

struct MarchFrame;
struct RayState;

// Everything constant over a march, per lane. Lane k is component k of the
// march volume: channel texture × 4 + k of the request.
struct MarchSetup {
  f4 scale, bias;  // normalized = stored × scale + bias
  f4 low, high, offset, riseInv, riseOne, fallInv, fallOne;
  f4 gammaInv, alpha, boundaryLo, boundaryHi, ambient, diffuse, specular, shininess;
  f4 red, green, blue;
  f4 gradX, gradY, gradZ;  // stored-unit differences to normalized gradient
  i4 mip, composited, shade, boundary, mixed, independent;
  bool anyGamma = false, anyBoundary = false, anyShade = false, anyMip = false;
  bool anyComposited = false, anyMixed = false;
  std::array<int, kLanes> slotOf{};
  int slotCount = 0, mixedSlot = -1;
  unsigned mipSlots = 0;
  // The shader's allOpaque() by the opaque slots' bits: every slot opaque,
  // or hidden under an opaque slot laid over it.
  std::array<bool, 1u << kLanes> finished{};
  // By the same bits: the composited lanes whose slot still shows (neither
  // opaque nor hidden), the only ones worth shading.
  std::array<i4, 1u << kLanes> liveLanes{};
  std::array<unsigned, kLanes> laneSlotBit{};  // independent lanes: their slot's bit
  unsigned mixedSlotBit = 0;
  float sampleRate = 1.0f;
  std::size_t slotBase = 0;
  const MarchVolume* volume = nullptr;
  RayState (*cast)(const MarchFrame&, const MarchSetup&, std::size_t, std::size_t, float,
                   float) = nullptr;
  const std::uint8_t* occupancy = nullptr;  // per block, bit k: lane k may show
  std::array<std::size_t, 3> grid{};
  const std::uint8_t* pairOccupancy = nullptr;  // the same per voxel-cell pair
  std::array<std::size_t, 3> pairGrid{};
};

// The frame's geometry, shared by every ray.
struct MarchFrame {
  const FrameRequest* request = nullptr;
  RayGeometry geo;
  glm::vec4 viewDepthRow{0.0f};
  FrameRequest::Region region;
  bool skipping = true;
};

// The accumulators of one ray of a march: the mixed slot, one slot per
// independent lane, the maximum per MIP lane.
struct RayState {
  float mixR = 0, mixG = 0, mixB = 0, mixA = 0;
  f4 r = splat(0.0f), g = splat(0.0f), b = splat(0.0f), a = splat(0.0f);
  f4 maxValue = splat(-1.0f);
  // Samples interpolated (not skipped as empty) and of those, the shaded
  // ones (gradients read): for the benchmarks' samples per second.
  std::uint32_t samples = 0, shaded = 0;

  // Bit s: slot s is opaque (MIP slots never are).
  FLUXEL_INLINE unsigned opaqueSlots(const MarchSetup& m) const {
    const i4 laneOpaque = a > splat(0.995f);
    unsigned opaque = 0;
    for (std::size_t k = 0; k < kLanes; ++k)
      opaque |= m.laneSlotBit[k] & static_cast<unsigned>(laneOpaque[k]);
    if (mixA > 0.995f)
      opaque |= m.mixedSlotBit;
    return opaque;
  }
};

// The ray loop for pixel (px, py) of the frame, over the samples with t in
// [tBegin, tEnd) (the volume between two mesh surfaces), compiled for the baseline
// instruction set and, where the processor has them, for AVX2 and FMA
// (about 15 % faster): the function for data of `type` on this processor.
using CastFn = RayState (*)(const MarchFrame&, const MarchSetup&, std::size_t, std::size_t, float,
                            float);
CastFn castFunction(VoxelType type);

}  // namespace fluxel::march

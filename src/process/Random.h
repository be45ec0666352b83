#pragma once

#include <cstdint>

namespace fluxel {

// Our own generators and distributions. The std:: distributions are not
// specified bit for bit, so the same seed gives other numbers with another
// standard library; everything here is integer arithmetic plus IEEE-exact
// operations, so a seed means the same data everywhere.

// One step of splitmix64: a strong 64-bit mixer, used to seed and to hash.
constexpr std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Hashes a few values into one, order-sensitive: used to derive independent
// streams (per channel, per slice, per object) from the user's seed, so that
// work split over threads draws the same numbers however it is split.
constexpr std::uint64_t hashCombine(std::uint64_t seed, std::uint64_t a, std::uint64_t b = 0,
                                    std::uint64_t c = 0) {
  std::uint64_t s = seed;
  std::uint64_t h = splitmix64(s);
  s = h ^ a;
  h = splitmix64(s);
  s = h ^ b;
  h = splitmix64(s);
  s = h ^ c;
  return splitmix64(s);
}

// Hash of a voxel position and an object id to [0, 1): per-voxel texture
// that does not depend on the order in which voxels are visited.
inline float hashToUnit(std::uint32_t x, std::uint32_t y, std::uint32_t z, std::uint32_t id) {
  std::uint32_t h = x * 0x8DA6B343u ^ y * 0xD8163841u ^ z * 0xCB1AB31Fu ^ id * 0x9E3779B1u;
  h ^= h >> 16;
  h *= 0x7FEB352Du;
  h ^= h >> 15;
  h *= 0x846CA68Bu;
  h ^= h >> 16;
  return static_cast<float>(h >> 8) * (1.0f / 16777216.0f);
}

// xoshiro256**: fast, small state, good statistical quality.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) {
    std::uint64_t s = seed;
    for (std::uint64_t& word : state_) {
      word = splitmix64(s);
    }
  }

  std::uint64_t next() {
    const std::uint64_t result = rotl(state_[1] * 5, 7) * 9;
    const std::uint64_t t = state_[1] << 17;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= t;
    state_[3] = rotl(state_[3], 45);
    return result;
  }

  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Uniform integer in [0, n), n > 0 (the tiny modulo bias is irrelevant here).
  std::uint64_t below(std::uint64_t n) { return next() % n; }
  bool chance(double p) { return uniform() < p; }

  // Standard normal, approximated by the sum of four 16-bit uniforms
  // (Irwin-Hall): exact integer arithmetic, so portable, and its tails stop
  // at ±3.46σ, which only keeps sizes and brightnesses away from extremes.
  double normal() { return fourUniformsToNormal(next()); }

  // Two cheaper normals from one draw (four 8-bit uniforms each), for the
  // per-voxel sensor noise where 8-bit output hides the coarse steps.
  void normalPair(float& a, float& b) {
    const std::uint64_t r = next();
    a = bytesToNormal(static_cast<std::uint32_t>(r));
    b = bytesToNormal(static_cast<std::uint32_t>(r >> 32));
  }

  static double fourUniformsToNormal(std::uint64_t r) {
    const std::uint64_t sum =
        (r & 0xFFFF) + ((r >> 16) & 0xFFFF) + ((r >> 32) & 0xFFFF) + (r >> 48);
    // Mean 4 * 32767.5, standard deviation 65536 * sqrt(4 / 12).
    return (static_cast<double>(sum) - 131070.0) * (1.0 / 37837.23);
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

  static float bytesToNormal(std::uint32_t r) {
    const std::uint32_t sum = (r & 0xFF) + ((r >> 8) & 0xFF) + ((r >> 16) & 0xFF) + (r >> 24);
    // Mean 4 * 127.5, standard deviation sqrt(4 * (256^2 - 1) / 12).
    return (static_cast<float>(sum) - 510.0f) * (1.0f / 147.80166f);
  }

  std::uint64_t state_[4];
};

}  // namespace fluxel

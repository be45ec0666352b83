#include "process/MedianFilter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "core/Error.h"
#include "process/SampleGenerator.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

// A volume of random values of type T; for integers over the whole type
// range, often with many equal values (ties are where selection bugs hide).
template <typename T>
Volume randomVolume(Extent e, std::uint32_t seed, bool fewValues = false) {
  Volume v = Volume::allocate(voxelTypeOf<T>(), e);
  v.setSpacing({0.3, 0.4, 1.7});
  v.setUnit("µm");
  std::mt19937 rng(seed);
  for (T& x : v.voxels<T>()) {
    if constexpr (std::is_floating_point_v<T>) {
      x = fewValues ? static_cast<float>(rng() % 5) - 2.0f
                    : std::normal_distribution<float>(0.0f, 1000.0f)(rng);
    } else {
      x = static_cast<T>(fewValues ? rng() % 4 : rng());
    }
  }
  return v;
}

// The definition, voxel by voxel: gather the clamped (edge-replicated)
// neighbourhood and take its middle element.
template <typename T>
Volume bruteForceMedian(const Volume& in, std::size_t r, std::size_t rz) {
  const Extent e = in.extent();
  Volume out = Volume::allocate(in.type(), e);
  const auto src = in.voxels<T>();
  auto dst = out.voxels<T>();
  const auto clampTo = [](std::ptrdiff_t i, std::size_t n) {
    return static_cast<std::size_t>(
        std::clamp<std::ptrdiff_t>(i, 0, static_cast<std::ptrdiff_t>(n) - 1));
  };
  std::vector<T> window;
  const auto ir = static_cast<std::ptrdiff_t>(r), irz = static_cast<std::ptrdiff_t>(rz);
  for (std::size_t z = 0; z < e.z; ++z) {
    for (std::size_t y = 0; y < e.y; ++y) {
      for (std::size_t x = 0; x < e.x; ++x) {
        window.clear();
        for (std::ptrdiff_t dz = -irz; dz <= irz; ++dz) {
          for (std::ptrdiff_t dy = -ir; dy <= ir; ++dy) {
            for (std::ptrdiff_t dx = -ir; dx <= ir; ++dx) {
              const std::size_t xx = clampTo(static_cast<std::ptrdiff_t>(x) + dx, e.x);
              const std::size_t yy = clampTo(static_cast<std::ptrdiff_t>(y) + dy, e.y);
              const std::size_t zz = clampTo(static_cast<std::ptrdiff_t>(z) + dz, e.z);
              window.push_back(src[in.index(xx, yy, zz)]);
            }
          }
        }
        std::nth_element(window.begin(), window.begin() + window.size() / 2, window.end());
        dst[in.index(x, y, z)] = window[window.size() / 2];
      }
    }
  }
  return out;
}

template <typename T>
void expectSameVoxels(const Volume& actual, const Volume& expected, const std::string& what) {
  ASSERT_EQ(actual.extent(), expected.extent()) << what;
  const auto a = actual.voxels<T>(), b = expected.voxels<T>();
  const Extent e = actual.extent();
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i] != b[i]) {
      const std::size_t x = i % e.x, y = i / e.x % e.y, z = i / (e.x * e.y);
      FAIL() << what << ": voxel (" << x << ", " << y << ", " << z << ") is " << +a[i]
             << ", expected " << +b[i];
    }
  }
}

std::vector<MedianSimd> supportedSimds() {
  std::vector<MedianSimd> all;
  for (MedianSimd s : {MedianSimd::Baseline, MedianSimd::Avx2, MedianSimd::Avx512}) {
    if (simdSupported(s))
      all.push_back(s);
  }
  return all;
}

// Odd sizes: rows shorter than one vector, rows a vector and a bit, one-voxel
// axes (all neighbours replicated), and an ordinary block.
const Extent kShapes[] = {{1, 1, 1}, {5, 3, 2}, {17, 4, 3}, {70, 9, 5}, {131, 6, 4}, {33, 1, 7}};

template <typename T>
void checkAgainstBruteForce() {
  std::uint32_t seed = 1;
  for (const Extent& e : kShapes) {
    for (bool fewValues : {false, true}) {
      const Volume in = randomVolume<T>(e, seed++, fewValues);
      const Volume before = in.clone();
      for (std::size_t r : {1u, 2u}) {
        for (std::size_t rz : {0u, 1u, 2u}) {
          const Volume expected = bruteForceMedian<T>(in, r, rz);
          for (MedianSimd simd : supportedSimds()) {
            for (unsigned threads : {1u, 3u}) {
              MedianOptions o;
              o.radius = r;
              o.zRadius = rz;
              o.threads = threads;
              o.simd = simd;
              const Volume out = medianFilter(in, o);
              const std::string what =
                  std::string(toString(in.type())) + " " + std::to_string(e.x) + "×" +
                  std::to_string(e.y) + "×" + std::to_string(e.z) + " r=" + std::to_string(r) +
                  " rz=" + std::to_string(rz) + " simd=" + std::to_string(static_cast<int>(simd)) +
                  " threads=" + std::to_string(threads);
              expectSameVoxels<T>(out, expected, what);
              EXPECT_EQ(out.spacing(), in.spacing());
              EXPECT_EQ(out.unit(), in.unit());
            }
          }
        }
      }
      // The input is never written.
      ASSERT_EQ(std::memcmp(in.bytes().data(), before.bytes().data(), in.byteSize()), 0);
    }
  }
}

TEST(MedianFilter, MatchesBruteForceOnUint8IncludingEdges) {
  checkAgainstBruteForce<std::uint8_t>();
}
TEST(MedianFilter, MatchesBruteForceOnUint16IncludingEdges) {
  checkAgainstBruteForce<std::uint16_t>();
}
TEST(MedianFilter, MatchesBruteForceOnFloatIncludingEdges) {
  checkAgainstBruteForce<float>();
}

TEST(MedianFilter, DefaultZRadiusIsTheXyRadius) {
  const Volume in = randomVolume<std::uint8_t>({20, 11, 9}, 99);
  MedianOptions o;
  o.radius = 2;
  expectSameVoxels<std::uint8_t>(medianFilter(in, o), bruteForceMedian<std::uint8_t>(in, 2, 2),
                                 "5×5×5");
}

TEST(MedianFilter, RejectsUnsupportedWindows) {
  const Volume in = randomVolume<std::uint8_t>({4, 4, 4}, 1);
  MedianOptions o;
  o.radius = 3;
  EXPECT_THROW(medianFilter(in, o), Error);
  o.radius = 0;
  EXPECT_THROW(medianFilter(in, o), Error);
  o.radius = 1;
  o.zRadius = 3;
  try {
    medianFilter(in, o);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::InvalidArgument);
  }
}

TEST(MedianFilter, EmptyVolumeGivesEmptyVolume) {
  const Volume in = Volume::allocate(VoxelType::UInt16, {0, 5, 5});
  const Volume out = medianFilter(in);
  EXPECT_EQ(out.extent(), in.extent());
  EXPECT_EQ(out.type(), VoxelType::UInt16);
}

// Salt-and-pepper noise (voxels set to 0 or 255) on the sample dataset: a
// 3×3×3 median removes nearly all of it, leaving the picture close to the
// clean one, which the noisy version is far from.
TEST(MedianFilter, RemovesSaltAndPepperNoiseFromTheSample) {
  SampleOptions so;
  so.size = {160, 160, 48};
  so.channels = 2;
  const Dataset clean = generateSample(so);
  for (std::size_t c = 0; c < clean.channelCount(); ++c) {
    const Volume& truth = clean.volume(c);
    Volume noisy = truth.clone();
    std::mt19937 rng(static_cast<std::uint32_t>(7 + c));
    auto v = noisy.voxels<std::uint8_t>();
    std::size_t hits = 0;
    for (auto& x : v) {
      const auto r = rng() % 100;
      if (r < 10) {  // 10 % of voxels hit, half salt, half pepper
        x = r < 5 ? 255 : 0;
        ++hits;
      }
    }
    ASSERT_GT(hits, v.size() / 20);
    const auto meanAbsError = [&](const Volume& a) {
      const auto p = a.voxels<std::uint8_t>(), q = truth.voxels<std::uint8_t>();
      double sum = 0;
      for (std::size_t i = 0; i < p.size(); ++i)
        sum += std::abs(int(p[i]) - int(q[i]));
      return sum / static_cast<double>(p.size());
    };
    const Volume denoised = medianFilter(noisy);
    const double before = meanAbsError(noisy), after = meanAbsError(denoised);
    // The median of the clean sample itself differs from it by its own
    // smoothing: the denoised error must be close to that floor.
    const double floor = meanAbsError(medianFilter(truth));
    SCOPED_TRACE("channel " + std::to_string(c));
    EXPECT_GT(before, 5.0);
    EXPECT_LT(after, before / 4.0);
    EXPECT_LT(after, floor * 1.5 + 0.5);
    // Salt: the clean sample has few saturated voxels, the filtered one no
    // more than a handful of isolated ones survive.
    const auto countAt = [](const Volume& a, std::uint8_t value) {
      const auto p = a.voxels<std::uint8_t>();
      return std::count(p.begin(), p.end(), value);
    };
    EXPECT_LE(countAt(denoised, 255), countAt(truth, 255) + 10);
  }
}

TEST(MedianFilter, DatasetFiltersOnlyTheChosenChannelAndCopiesTheOthers) {
  Dataset d({{"a", {}}, {"b", {}}, {"c", {}}}, 2);
  std::uint32_t seed = 3;
  for (std::size_t t = 0; t < 2; ++t) {
    for (std::size_t c = 0; c < 3; ++c)
      d.setVolume(c, t, randomVolume<std::uint16_t>({12, 7, 5}, seed++));
  }
  d.setSource("in.tif");
  MedianOptions o;
  o.zRadius = 0;
  const Dataset out = medianFilter(d, o, 1);
  ASSERT_EQ(out.channelCount(), 3u);
  ASSERT_EQ(out.frameCount(), 2u);
  EXPECT_EQ(out.channels()[1].name, "b");
  EXPECT_EQ(out.source(), "in.tif");
  for (std::size_t t = 0; t < 2; ++t) {
    for (std::size_t c = 0; c < 3; ++c) {
      const Volume& in = d.volume(c, t);
      const Volume expected = c == 1 ? bruteForceMedian<std::uint16_t>(in, 1, 0) : in.clone();
      expectSameVoxels<std::uint16_t>(
          out.volume(c, t), expected,
          "channel " + std::to_string(c) + " frame " + std::to_string(t));
    }
  }
  EXPECT_THROW(medianFilter(d, o, 3), Error);
  // All channels when none is named.
  const Dataset all = medianFilter(d, o);
  expectSameVoxels<std::uint16_t>(
      all.volume(2, 1), bruteForceMedian<std::uint16_t>(d.volume(2, 1), 1, 0), "all channels");
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

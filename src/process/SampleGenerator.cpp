// Renders the synthetic specimen of SampleScene into uint8 channels, the way
// a confocal microscope would record it: objects, blurred by an anisotropic
// point-spread function, dimmer with depth, on a dark level with read noise
// and shot noise.
//
// Each thread renders one slab of slices of every channel: it draws a
// slice, blurs it in x and y, keeps it in a small ring, and as soon as the
// ring holds a slice's z neighbours blurs along z and records it with noise.
// No full-size float buffer is needed, so memory stays at the output.
// Each voxel's value is computed by the same arithmetic whichever thread
// handles it, and noise comes from a stream per (channel, slice), so the
// bytes do not depend on the thread count.

#include "process/SampleGenerator.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "core/Error.h"
#include "core/Parallel.h"
#include "process/Random.h"
#include "process/SampleScene.h"

namespace fluxel {
namespace {

using sample::ChannelScene;
using sample::Scene;

// Beyond this the request is a mistake rather than a test stack.
constexpr std::size_t kMaxDimension = 1u << 16;
constexpr std::size_t kMaxBytes = std::size_t{8} << 30;

// `inMemory`: the whole sample is made at once, so its bytes are limited.
void validate(const SampleOptions& o, bool inMemory) {
  const Extent& s = o.size;
  if (s.x == 0 || s.y == 0 || s.z == 0) {
    throw Error(ErrorCode::InvalidArgument, "sample size " + std::to_string(s.x) + "×" +
                                                std::to_string(s.y) + "×" + std::to_string(s.z) +
                                                " is empty: every dimension must be at least 1");
  }
  if (o.channels < 1 || o.channels > 4) {
    throw Error(ErrorCode::InvalidArgument,
                "a sample has 1 to 4 channels, not " + std::to_string(o.channels));
  }
  if (s.x > kMaxDimension || s.y > kMaxDimension || s.z > kMaxDimension) {
    throw Error(ErrorCode::InvalidArgument,
                "sample dimensions are limited to " + std::to_string(kMaxDimension) + " voxels");
  }
  // Each factor is at most 2^16 and channels at most 4, so this cannot overflow.
  const std::size_t bytes = s.x * s.y * s.z * o.channels;
  if (inMemory && bytes > kMaxBytes) {
    throw Error(ErrorCode::InvalidArgument,
                "a sample of " + std::to_string(s.x) + "×" + std::to_string(s.y) + "×" +
                    std::to_string(s.z) + "×" + std::to_string(o.channels) + " would take " +
                    std::to_string(bytes >> 20) + " MiB, over the limit of " +
                    std::to_string(kMaxBytes >> 20) + " MiB");
  }
  for (int a = 0; a < 3; ++a) {
    const double v = o.spacing[a];
    if (!(v > 0.0) || !std::isfinite(v)) {
      throw Error(ErrorCode::InvalidArgument,
                  "sample voxel spacing must be positive and finite, not " + std::to_string(v));
    }
  }
}

std::vector<ChannelInfo> channelInfos(std::size_t count) {
  // Fiji's composite defaults, with magenta for nuclei as in the paper's figures.
  const ChannelInfo all[] = {
      {"Fibres", glm::vec3(0.0f, 1.0f, 0.0f)},
      {"Nuclei", glm::vec3(1.0f, 0.0f, 1.0f)},
      {"Muscle", glm::vec3(0.0f, 0.0f, 1.0f)},
      {"Tissue", glm::vec3(1.0f, 1.0f, 1.0f)},
  };
  return {all, all + count};
}

// Normalised Gaussian weights for offsets -r..r, r = ceil(3σ).
std::vector<float> gaussianKernel(float sigma) {
  const int r = std::max(1, static_cast<int>(std::ceil(3.0f * sigma)));
  std::vector<double> w(2 * static_cast<std::size_t>(r) + 1);
  double sum = 0.0;
  for (int i = -r; i <= r; ++i) {
    const double x = static_cast<double>(i) / sigma;
    w[i + r] = std::exp(-0.5 * x * x);
    sum += w[i + r];
  }
  std::vector<float> out(w.size());
  for (std::size_t i = 0; i < w.size(); ++i) {
    out[i] = static_cast<float>(w[i] / sum);
  }
  return out;
}

// out = Σ_k w[k] rows[k], over n contiguous values: the taps are whole rows
// (of one slice for the y blur, of neighbouring slices for the z blur), so
// the inner loop is a plain vectorisable multiply-add.
void weightedSum(const std::vector<const float*>& rows, const std::vector<float>& w, float* out,
                 std::size_t n) {
  // Blocks of 16 accumulate in registers over all taps, rather than
  // streaming `out` through memory once per tap.
  constexpr std::size_t kBlock = 16;
  std::size_t x = 0;
  for (; x + kBlock <= n; x += kBlock) {
    float acc[kBlock] = {};
    for (std::size_t k = 0; k < w.size(); ++k) {
      const float wk = w[k];
      const float* in = rows[k] + x;
      for (std::size_t j = 0; j < kBlock; ++j) {
        acc[j] += wk * in[j];
      }
    }
    for (std::size_t j = 0; j < kBlock; ++j) {
      out[x + j] = acc[j];
    }
  }
  for (; x < n; ++x) {
    float acc = 0.0f;
    for (std::size_t k = 0; k < w.size(); ++k) {
      acc += w[k] * rows[k][x];
    }
    out[x] = acc;
  }
}

// Blurs one row along x. The border repeats the edge value, so flat regions
// stay flat up to the faces.
void blurRow(const float* in, float* out, std::size_t n, const std::vector<float>& w) {
  const std::size_t r = w.size() / 2;
  auto clamped = [&](std::size_t i) {
    float acc = 0.0f;
    for (std::size_t k = 0; k < w.size(); ++k) {
      const std::size_t j = i + k < r ? 0 : std::min(n - 1, i + k - r);
      acc += w[k] * in[j];
    }
    out[i] = acc;
  };
  if (n <= 2 * r) {
    for (std::size_t i = 0; i < n; ++i) {
      clamped(i);
    }
    return;
  }
  // The interior as a weighted sum of the row shifted by each tap.
  std::vector<const float*> shifted(w.size());
  for (std::size_t k = 0; k < w.size(); ++k) {
    shifted[k] = in + k;
  }
  weightedSum(shifted, w, out + r, n - 2 * r);
  for (std::size_t i = 0; i < r; ++i) {
    clamped(i);
    clamped(n - 1 - i);
  }
}

// √x to about 0.2% for x > 0 (one Newton step from the classic bit trick).
// Ample for a noise amplitude, and unlike std::sqrt, which must set errno
// for negative input, it lets the compiler vectorise the recording loop.
float noiseSqrt(float x) {
  float y = std::bit_cast<float>(0x5F3759DFu - (std::bit_cast<std::uint32_t>(x) >> 1));
  y *= 1.5f - 0.5f * x * y * y;
  return x * y;
}

// Renders output slices [z0, z1). Slices are drawn and blurred in x and y
// once each into a ring of the 2r + 1 that the z blur needs, so memory stays
// at a few slices per thread however deep the stack. The r slices either
// side of a slab are drawn by both neighbours, identically, so slab
// boundaries leave no trace in the data.
class SlabRenderer {
 public:
  SlabRenderer(const Scene& scene, const std::vector<float>& kx, const std::vector<float>& ky,
               const std::vector<float>& kz)
      : scene_(scene),
        kx_(kx),
        ky_(ky),
        kz_(kz),
        nx_(scene.size.x),
        ny_(scene.size.y),
        r_(kz.size() / 2),
        ring_((2 * r_ + 1) * nx_ * ny_),
        tmp_(nx_ * ny_),
        acc_(nx_),
        noise_(nx_ + 1) {}

  // Into `out`, which holds the slices from `outZ0` on.
  void render(const ChannelScene& channel, const sample::SliceBins& bins, std::size_t z0,
              std::size_t z1, std::uint64_t stream, std::uint8_t* out, std::size_t outZ0) {
    const std::size_t last = scene_.size.z - 1;
    std::size_t next = z0 > r_ ? z0 - r_ : 0;  // the next slice to draw
    for (std::size_t z = z0; z < z1; ++z) {
      for (; next <= std::min(last, z + r_); ++next) {
        drawSlice(channel, bins, next);
      }
      recordSlice(channel, z, hashCombine(stream, z), out + (z - outZ0) * nx_ * ny_);
    }
  }

 private:
  float* slot(std::size_t z) { return ring_.data() + (z % (2 * r_ + 1)) * nx_ * ny_; }

  void drawSlice(const ChannelScene& channel, const sample::SliceBins& bins, std::size_t z) {
    float* slice = slot(z);
    sample::drawSlice(scene_, channel, bins, z, slice);
    for (std::size_t y = 0; y < ny_; ++y) {
      blurRow(slice + y * nx_, tmp_.data() + y * nx_, nx_, kx_);
    }
    const auto r = static_cast<std::ptrdiff_t>(ky_.size() / 2);
    const auto last = static_cast<std::ptrdiff_t>(ny_) - 1;
    std::vector<const float*> rows(ky_.size());
    for (std::ptrdiff_t y = 0; y <= last; ++y) {
      for (std::ptrdiff_t k = -r; k <= r; ++k) {
        rows[k + r] = tmp_.data() + std::clamp(y + k, std::ptrdiff_t{0}, last) * nx_;
      }
      weightedSum(rows, ky_, slice + y * nx_, nx_);
    }
  }

  // Blurs along z from the ring, attenuates with depth, then records with
  // offset, read noise and shot noise from the slice's own stream.
  void recordSlice(const ChannelScene& channel, std::size_t z, std::uint64_t stream,
                   std::uint8_t* out) {
    const auto r = static_cast<std::ptrdiff_t>(r_);
    const auto last = static_cast<std::ptrdiff_t>(scene_.size.z) - 1;
    const float depth = (static_cast<float>(z) + 0.5f) / static_cast<float>(scene_.size.z);
    const auto attenuation = static_cast<float>(std::exp(-scene_.depthAttenuation * depth));
    const float read2 = channel.readNoise * channel.readNoise;
    const float gain = channel.gain, offset = channel.offset;
    std::vector<float*> slices(kz_.size());
    for (std::ptrdiff_t k = -r; k <= r; ++k) {
      slices[k + r] = slot(std::clamp(static_cast<std::ptrdiff_t>(z) + k, std::ptrdiff_t{0}, last));
    }
    std::vector<const float*> rows(kz_.size());
    Rng rng(stream);
    for (std::size_t y = 0; y < ny_; ++y) {
      for (std::size_t k = 0; k < rows.size(); ++k) {
        rows[k] = slices[k] + y * nx_;
      }
      weightedSum(rows, kz_, acc_.data(), nx_);
      for (std::size_t x = 0; x < nx_; x += 2) {
        rng.normalPair(noise_[x], noise_[x + 1]);
      }
      // Locals, so the byte stores below cannot alias them.
      const float* acc = acc_.data();
      const float* noise = noise_.data();
      std::uint8_t* row = out + y * nx_;
      for (std::size_t x = 0, n = nx_; x < n; ++x) {
        // Photon (shot) noise grows with the signal, read noise does not; a
        // Gaussian with the Poisson variance is close enough at these counts.
        const float signal = std::max(0.0f, acc[x] * attenuation);
        const float v = offset + signal + noise[x] * noiseSqrt(read2 + gain * signal);
        row[x] = static_cast<std::uint8_t>(std::min(std::max(v + 0.5f, 0.0f), 255.0f));
      }
    }
  }

  const Scene& scene_;
  const std::vector<float>&kx_, &ky_, &kz_;
  std::size_t nx_, ny_, r_;
  std::vector<float> ring_, tmp_, acc_, noise_;
};

}  // namespace

Dataset generateSample(const SampleOptions& options) {
  validate(options, true);
  const Scene scene = sample::buildScene(options);
  const Extent size = options.size;

  Dataset dataset(channelInfos(options.channels), 1);
  dataset.setSource("sample:seed=" + std::to_string(options.seed));
  dataset.setReader("sample");
  std::vector<sample::SliceBins> bins;
  std::vector<std::uint8_t*> outputs;
  for (std::size_t c = 0; c < options.channels; ++c) {
    bins.push_back(sample::binBySlice(scene.channels[c], size.z));
    Volume volume = Volume::allocate(VoxelType::UInt8, size);
    volume.setSpacing(options.spacing);
    volume.setUnit("µm");
    outputs.push_back(volume.voxels<std::uint8_t>().data());
    dataset.setVolume(c, 0, std::move(volume));
  }

  const std::vector<float> kx = gaussianKernel(scene.blurSigma.x);
  const std::vector<float> ky = gaussianKernel(scene.blurSigma.y);
  const std::vector<float> kz = gaussianKernel(scene.blurSigma.z);
  // One slab per thread: every slab redraws 2r slices, so fewer, larger
  // slabs waste less, and the per-slice work is nearly uniform, so they
  // balance. The slab count changes only who computes a slice, not its value.
  const std::size_t r = kz.size() / 2;
  const std::size_t slabs =
      resolveThreads(options.threads, std::max<std::size_t>(1, size.z / (2 * r + 1)));
  parallelFor(0, slabs, options.threads, [&](std::size_t s) {
    SlabRenderer renderer(scene, kx, ky, kz);
    for (std::size_t c = 0; c < options.channels; ++c) {
      renderer.render(scene.channels[c], bins[c], s * size.z / slabs, (s + 1) * size.z / slabs,
                      hashCombine(options.seed, 0x401, c), outputs[c], 0);
    }
  });
  return dataset;
}

namespace {

// The sample drawn slab by slab as it is read: the scene is built once,
// and each slab is split among the threads as generateSample splits the
// whole, so its bytes are the same.
class SampleSlabs final : public SlabSource {
 public:
  explicit SampleSlabs(const SampleOptions& options)
      : options_(options),
        scene_(sample::buildScene(options)),
        kx_(gaussianKernel(scene_.blurSigma.x)),
        ky_(gaussianKernel(scene_.blurSigma.y)),
        kz_(gaussianKernel(scene_.blurSigma.z)) {
    for (std::size_t c = 0; c < options.channels; ++c)
      bins_.push_back(sample::binBySlice(scene_.channels[c], options.size.z));
  }

  std::vector<Volume> readSlab(std::size_t frame, std::size_t z0, std::size_t z1) const override {
    const Extent size = options_.size;
    if (frame != 0 || z0 >= z1 || z1 > size.z)
      throw Error(ErrorCode::InvalidArgument, "planes " + std::to_string(z0) + " to " +
                                                  std::to_string(z1) + " are outside the sample");
    std::vector<Volume> volumes;
    std::vector<std::uint8_t*> outputs;
    for (std::size_t c = 0; c < options_.channels; ++c) {
      Volume v = Volume::allocate(VoxelType::UInt8, {size.x, size.y, z1 - z0});
      v.setSpacing(options_.spacing);
      v.setUnit("µm");
      outputs.push_back(v.voxels<std::uint8_t>().data());
      volumes.push_back(std::move(v));
    }
    const std::size_t r = kz_.size() / 2, depth = z1 - z0;
    const std::size_t parts =
        resolveThreads(options_.threads, std::max<std::size_t>(1, depth / (2 * r + 1)));
    parallelFor(0, parts, options_.threads, [&](std::size_t s) {
      SlabRenderer renderer(scene_, kx_, ky_, kz_);
      for (std::size_t c = 0; c < options_.channels; ++c) {
        renderer.render(scene_.channels[c], bins_[c], z0 + s * depth / parts,
                        z0 + (s + 1) * depth / parts, hashCombine(options_.seed, 0x401, c),
                        outputs[c], z0);
      }
    });
    return volumes;
  }

 private:
  SampleOptions options_;
  Scene scene_;
  std::vector<float> kx_, ky_, kz_;
  std::vector<sample::SliceBins> bins_;
};

}  // namespace

SlabSeries sampleSeries(const SampleOptions& options) {
  validate(options, false);
  SlabSeries series;
  series.shape = {VoxelType::UInt8, options.size, options.spacing, "µm", options.channels};
  series.frames = 1;
  series.channels = channelInfos(options.channels);
  series.source = "sample:seed=" + std::to_string(options.seed);
  series.reader = "sample";
  series.slabs = std::make_shared<SampleSlabs>(options);
  return series;
}

}  // namespace fluxel

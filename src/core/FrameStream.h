#pragma once

#include <condition_variable>
#include <cstddef>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <glm/vec3.hpp>

#include "core/Volume.h"

namespace fluxel {

// Reads the channels of one time point of a series from its file(s), for a
// dataset that keeps only some time points in memory (a streamed dataset).
// A reader makes one when it opens a series; it holds what it learnt from
// the header, so a time point is read without parsing the file again.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // The volumes of time point `frame`, one per channel, of the series'
  // type and extent; throws Error naming the file. Called from one thread
  // at a time.
  virtual std::vector<Volume> readFrame(std::size_t frame) const = 0;
};

// What every volume of a streamed series shares.
struct FrameShape {
  VoxelType type = VoxelType::UInt8;
  Extent extent;
  glm::dvec3 spacing{1.0, 1.0, 1.0};
  std::string unit;
  std::size_t channels = 1;
  std::size_t frameBytes() const { return extent.voxelCount() * bytesPerVoxel(type) * channels; }
};

// The loader thread of a streamed dataset: it reads the time point asked
// for, one at a time, from the dataset's FrameSource. Every read runs on it,
// so a source is never called from two threads. A time point asked for
// ahead (prefetch) is kept until it is taken or another is asked for.
class FrameLoader {
 public:
  explicit FrameLoader(std::shared_ptr<const FrameSource> source);
  ~FrameLoader();
  FrameLoader(const FrameLoader&) = delete;
  FrameLoader& operator=(const FrameLoader&) = delete;

  // The volumes of `frame`: the prefetched ones when they are (or are being)
  // read, else read now; waits for them. Rethrows what the read threw.
  std::vector<Volume> take(std::size_t frame);
  // Starts reading `frame` ahead, replacing a prefetch not yet taken.
  void prefetch(std::size_t frame);
  // The time point being read or kept ahead, if any.
  std::optional<std::size_t> pending() const;
  // Time points read so far (a prefetch counts once it has run).
  std::size_t reads() const;

 private:
  void run();

  std::shared_ptr<const FrameSource> source_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::optional<std::size_t> wanted_;  // the time point to read next
  std::optional<std::size_t> reading_;
  std::optional<std::size_t> ready_;  // what `result_` holds
  std::vector<Volume> result_;
  std::exception_ptr error_;
  std::size_t reads_ = 0;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace fluxel

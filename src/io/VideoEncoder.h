#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>

#include <glm/vec3.hpp>

#include "core/Image.h"

namespace fluxel {

struct VideoSettings {
  std::size_t width = 0, height = 0;  // of the frames given
  double fps = 30.0;
  // x264's constant rate factor (0 lossless … 51), unless a bit rate is set.
  double quality = 18.0;
  double bitrateKbps = 0.0;
  // H.264 in 4:2:0 needs even sizes: an odd width or height gains one
  // column or row of this colour, on the right or at the bottom.
  glm::vec3 padColor{0.0f};
};

// An MP4 file of H.264 video (yuv420p, BT.601 limited range, as players
// expect of it) written through FFmpeg's libraries. The file is an MP4
// whatever its name, so that a temporary name works (io/AtomicFile.h).
// Errors throw Error(WriteFailed) or, without an H.264 encoder in this
// FFmpeg, Error(Unsupported), naming the file.
class VideoEncoder {
 public:
  VideoEncoder(const std::filesystem::path& file, const VideoSettings& settings);
  ~VideoEncoder();  // without finish(): the file is closed unfinished
  VideoEncoder(const VideoEncoder&) = delete;
  VideoEncoder& operator=(const VideoEncoder&) = delete;

  // Appends a frame of the settings' size.
  void add(const Image& frame);
  // Flushes the encoder and writes the index; no frame may follow.
  void finish();

  // The encoded size: the frames' size, padded to even.
  std::size_t encodedWidth() const;
  std::size_t encodedHeight() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fluxel

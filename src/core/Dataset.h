#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "core/Volume.h"

namespace fluxel {

// What the file says about one channel: its name and display colour (RGB in
// [0, 1]) when it has them.
struct ChannelInfo {
  std::string name;
  std::optional<glm::vec3> color;
};

// A multi-channel, possibly time-lapse acquisition: channels × frames volumes
// of one extent, type and spacing.
class Dataset {
 public:
  Dataset() = default;
  Dataset(std::vector<ChannelInfo> channels, std::size_t frames);

  Dataset(Dataset&&) noexcept = default;
  Dataset& operator=(Dataset&&) noexcept = default;

  std::size_t channelCount() const { return channels_.size(); }
  std::size_t frameCount() const { return frames_; }
  const std::vector<ChannelInfo>& channels() const { return channels_; }
  std::vector<ChannelInfo>& channels() { return channels_; }

  Volume& volume(std::size_t channel, std::size_t frame = 0);
  const Volume& volume(std::size_t channel, std::size_t frame = 0) const;
  void setVolume(std::size_t channel, std::size_t frame, Volume volume);

  // Properties shared by all volumes, read from the first one.
  VoxelType type() const;
  Extent extent() const;
  glm::dvec3 spacing() const;
  std::string unit() const;
  // Sets spacing (and unit when not empty) on every volume.
  void setSpacing(const glm::dvec3& spacing, const std::string& unit = {});

  std::size_t byteSize() const;

  // Where the data came from and which reader read it (e.g. "tiff/imagej").
  const std::string& source() const { return source_; }
  void setSource(std::string source) { source_ = std::move(source); }
  const std::string& reader() const { return reader_; }
  void setReader(std::string reader) { reader_ = std::move(reader); }

  // Appends the channels of `other` (same extent, type and frames).
  void appendChannels(Dataset&& other);

 private:
  std::vector<ChannelInfo> channels_;
  std::size_t frames_ = 0;
  std::vector<Volume> volumes_;  // frame-major: volumes_[frame * channels + channel]
  std::string source_;
  std::string reader_;
};

}  // namespace fluxel

#include "core/Dataset.h"

#include <string>

#include "core/Error.h"

namespace fluxel {

Dataset::Dataset(std::vector<ChannelInfo> channels, std::size_t frames)
    : channels_(std::move(channels)), frames_(frames), volumes_(channels_.size() * frames) {}

Volume& Dataset::volume(std::size_t channel, std::size_t frame) {
  if (channel >= channels_.size() || frame >= frames_) {
    throw Error(ErrorCode::InvalidArgument, "channel " + std::to_string(channel) + ", frame " +
                                                std::to_string(frame) + " is out of range");
  }
  return volumes_[frame * channels_.size() + channel];
}

const Volume& Dataset::volume(std::size_t channel, std::size_t frame) const {
  return const_cast<Dataset*>(this)->volume(channel, frame);
}

void Dataset::setVolume(std::size_t channel, std::size_t frame, Volume volume) {
  this->volume(channel, frame) = std::move(volume);
}

VoxelType Dataset::type() const {
  return volumes_.empty() ? VoxelType::UInt8 : volumes_[0].type();
}
Extent Dataset::extent() const {
  return volumes_.empty() ? Extent{} : volumes_[0].extent();
}
glm::dvec3 Dataset::spacing() const {
  return volumes_.empty() ? glm::dvec3(1.0) : volumes_[0].spacing();
}
std::string Dataset::unit() const {
  return volumes_.empty() ? std::string() : volumes_[0].unit();
}

void Dataset::setSpacing(const glm::dvec3& spacing, const std::string& unit) {
  for (Volume& v : volumes_) {
    v.setSpacing(spacing);
    if (!unit.empty())
      v.setUnit(unit);
  }
}

std::size_t Dataset::byteSize() const {
  std::size_t total = 0;
  for (const Volume& v : volumes_)
    total += v.byteSize();
  return total;
}

void Dataset::appendChannels(Dataset&& other) {
  if (other.frames_ != frames_ || other.extent() != extent() || other.type() != type()) {
    throw Error(ErrorCode::Inconsistent, "cannot combine " + other.source_ + " as channels of " +
                                             source_ + ": size, type or frame count differ");
  }
  const std::size_t oldChannels = channels_.size();
  const std::size_t newChannels = oldChannels + other.channels_.size();
  std::vector<Volume> merged(newChannels * frames_);
  for (std::size_t t = 0; t < frames_; ++t) {
    for (std::size_t c = 0; c < oldChannels; ++c) {
      merged[t * newChannels + c] = std::move(volumes_[t * oldChannels + c]);
    }
    for (std::size_t c = 0; c < other.channels_.size(); ++c) {
      merged[t * newChannels + oldChannels + c] =
          std::move(other.volumes_[t * other.channels_.size() + c]);
    }
  }
  volumes_ = std::move(merged);
  for (ChannelInfo& info : other.channels_)
    channels_.push_back(std::move(info));
}

}  // namespace fluxel

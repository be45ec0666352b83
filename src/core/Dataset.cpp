#include "core/Dataset.h"

#include <algorithm>
#include <string>

#include "core/Error.h"

namespace fluxel {

// What a streamed series keeps besides its resident volumes.
struct Dataset::Stream {
  FrameShape shape;
  std::shared_ptr<const FrameSource> source;
  std::unique_ptr<FrameLoader> loader;
  std::size_t budget = 0;
  std::vector<std::size_t> recent;  // resident time points, shown most recently first
};

namespace {

// The channels of two series side by side: a time point of both, read one
// after the other.
class JoinedSource final : public FrameSource {
 public:
  JoinedSource(std::shared_ptr<const FrameSource> first, std::shared_ptr<const FrameSource> second)
      : first_(std::move(first)), second_(std::move(second)) {}
  std::vector<Volume> readFrame(std::size_t frame) const override {
    std::vector<Volume> volumes = first_->readFrame(frame);
    for (Volume& v : second_->readFrame(frame))
      volumes.push_back(std::move(v));
    return volumes;
  }

 private:
  std::shared_ptr<const FrameSource> first_, second_;
};

}  // namespace

namespace {

// Channels × frames volumes: a count a file states, checked before it sizes anything.
std::size_t volumeCount(std::size_t channels, std::size_t frames) {
  constexpr std::size_t kMax = std::size_t{1} << 24;
  if (channels > kMax || frames > kMax || channels * frames > kMax)
    throw Error(ErrorCode::TooLarge, std::to_string(channels) + " channels × " +
                                         std::to_string(frames) +
                                         " time points are more volumes than a dataset holds");
  return channels * frames;
}

}  // namespace

Dataset::Dataset(std::vector<ChannelInfo> channels, std::size_t frames)
    : channels_(std::move(channels)),
      frames_(frames),
      volumes_(volumeCount(channels_.size(), frames)) {}

Dataset Dataset::streamed(std::vector<ChannelInfo> channels, std::size_t frames,
                          const FrameShape& shape, std::shared_ptr<const FrameSource> source,
                          std::size_t budget) {
  Dataset d(std::move(channels), frames);
  d.stream_ = std::make_unique<Stream>();
  d.stream_->shape = shape;
  d.stream_->shape.channels = d.channels_.size();
  d.stream_->source = source;
  d.stream_->loader = std::make_unique<FrameLoader>(std::move(source));
  d.stream_->budget = budget;
  return d;
}

Dataset::Dataset() = default;
Dataset::Dataset(Dataset&&) noexcept = default;
Dataset& Dataset::operator=(Dataset&&) noexcept = default;
Dataset::~Dataset() = default;

Volume& Dataset::volume(std::size_t channel, std::size_t frame) {
  if (channel >= channels_.size() || frame >= frames_) {
    throw Error(ErrorCode::InvalidArgument, "channel " + std::to_string(channel) + ", frame " +
                                                std::to_string(frame) + " is out of range");
  }
  if (stream_ && !isResident(frame)) {
    throw Error(ErrorCode::InvalidArgument, source_,
                "time point " + std::to_string(frame + 1) + " of " + std::to_string(frames_) +
                    " is not in memory (it is read when shown)");
  }
  return volumes_[frame * channels_.size() + channel];
}

const Volume& Dataset::volume(std::size_t channel, std::size_t frame) const {
  return const_cast<Dataset*>(this)->volume(channel, frame);
}

void Dataset::setVolume(std::size_t channel, std::size_t frame, Volume volume) {
  if (stream_)
    throw Error(ErrorCode::InvalidArgument, source_, "a streamed series cannot be changed");
  this->volume(channel, frame) = std::move(volume);
}

bool Dataset::isResident(std::size_t frame) const {
  if (!stream_)
    return frame < frames_;
  return std::find(stream_->recent.begin(), stream_->recent.end(), frame) != stream_->recent.end();
}

void Dataset::placeFrame(std::size_t frame, std::vector<Volume> volumes) {
  const FrameShape& shape = stream_->shape;
  if (volumes.size() != channels_.size()) {
    throw Error(ErrorCode::Inconsistent, source_,
                "time point " + std::to_string(frame + 1) + " holds " +
                    std::to_string(volumes.size()) + " channels, the first " +
                    std::to_string(channels_.size()));
  }
  for (std::size_t c = 0; c < volumes.size(); ++c) {
    Volume& v = volumes[c];
    if (v.extent() != shape.extent || v.type() != shape.type) {
      throw Error(ErrorCode::Inconsistent, source_,
                  "time point " + std::to_string(frame + 1) +
                      " differs from the first in size or voxel type");
    }
    v.setSpacing(shape.spacing);
    v.setUnit(shape.unit);
    v.setShortLived(true);
    volumes_[frame * channels_.size() + c] = std::move(v);
  }
}

void Dataset::showFrame(std::size_t frame, std::optional<std::size_t> next) {
  if (frame >= frames_) {
    throw Error(ErrorCode::InvalidArgument, source_,
                "time point " + std::to_string(frame + 1) + " is past the last, " +
                    std::to_string(frames_));
  }
  if (!stream_)
    return;
  // The time point read ahead; frames_ for none.
  std::size_t upcoming = frames_;
  if (next.has_value() && next.value() < frames_ && next.value() != frame)
    upcoming = next.value();
  Stream& s = *stream_;
  if (!isResident(frame)) {
    placeFrame(frame, s.loader->take(frame));
    s.recent.insert(s.recent.begin(), frame);
  } else {
    std::erase(s.recent, frame);
    s.recent.insert(s.recent.begin(), frame);
  }
  // As many time points as the budget holds, and never fewer than the one
  // shown and the one read ahead.
  const std::size_t bytes = std::max<std::size_t>(s.shape.frameBytes(), 1);
  const std::size_t keep = std::max<std::size_t>(2, s.budget / bytes);
  const bool ahead = upcoming < frames_ && !isResident(upcoming);
  // What the loader holds or reads counts too.
  const std::optional<std::size_t> pending = s.loader->pending();
  const bool loading = ahead || (pending.has_value() && !isResident(pending.value()));
  const std::size_t limit = keep - (loading ? 1 : 0);
  for (std::size_t i = s.recent.size(); i-- > 0 && s.recent.size() > limit;) {
    const std::size_t t = s.recent[i];
    if (t == frame || t == upcoming)
      continue;
    for (std::size_t c = 0; c < channels_.size(); ++c)
      volumes_[t * channels_.size() + c] = Volume();
    s.recent.erase(s.recent.begin() + static_cast<std::ptrdiff_t>(i));
  }
  if (ahead)
    s.loader->prefetch(upcoming);
}

void Dataset::withFrame(std::size_t frame,
                        const std::function<void(const std::vector<const Volume*>&)>& use) const {
  std::vector<const Volume*> shown;
  if (isResident(frame)) {
    for (std::size_t c = 0; c < channels_.size(); ++c)
      shown.push_back(&volume(c, frame));
    use(shown);
    return;
  }
  if (!stream_)
    volume(0, frame);  // throws: out of range
  std::vector<Volume> read = stream_->loader->take(frame);
  for (const Volume& v : read)
    shown.push_back(&v);
  if (read.size() != channels_.size())
    throw Error(ErrorCode::Inconsistent, source_, "a time point holds another number of channels");
  use(shown);
}

std::size_t Dataset::residentBytes() const {
  std::size_t total = 0;
  for (const Volume& v : volumes_)
    total += v.byteSize();
  return total;
}

std::size_t Dataset::frameBudget() const {
  return stream_ ? stream_->budget : 0;
}

std::size_t Dataset::framesRead() const {
  return stream_ ? stream_->loader->reads() : 0;
}

VoxelType Dataset::type() const {
  if (stream_)
    return stream_->shape.type;
  return volumes_.empty() ? VoxelType::UInt8 : volumes_[0].type();
}
Extent Dataset::extent() const {
  if (stream_)
    return stream_->shape.extent;
  return volumes_.empty() ? Extent{} : volumes_[0].extent();
}
glm::dvec3 Dataset::spacing() const {
  if (stream_)
    return stream_->shape.spacing;
  return volumes_.empty() ? glm::dvec3(1.0) : volumes_[0].spacing();
}
std::string Dataset::unit() const {
  if (stream_)
    return stream_->shape.unit;
  return volumes_.empty() ? std::string() : volumes_[0].unit();
}

void Dataset::setSpacing(const glm::dvec3& spacing, const std::string& unit) {
  for (Volume& v : volumes_) {
    v.setSpacing(spacing);
    if (!unit.empty())
      v.setUnit(unit);
  }
  if (stream_) {
    stream_->shape.spacing = spacing;
    if (!unit.empty())
      stream_->shape.unit = unit;
  }
}

std::size_t Dataset::byteSize() const {
  if (stream_)
    return stream_->shape.frameBytes() * frames_;
  return residentBytes();
}

void Dataset::readWhole() {
  for (std::size_t t = 0; t < frames_; ++t) {
    if (!isResident(t))
      placeFrame(t, stream_->loader->take(t));
  }
  stream_.reset();
}

void Dataset::appendChannels(Dataset&& other) {
  if (other.frames_ != frames_ || other.extent() != extent() || other.type() != type()) {
    throw Error(ErrorCode::Inconsistent, "cannot combine " + other.source_ + " as channels of " +
                                             source_ + ": size, type or frame count differ");
  }
  if (stream_ && other.stream_) {
    auto joined = std::make_shared<JoinedSource>(stream_->source, other.stream_->source);
    // Each was opened with the budget of the whole.
    const std::size_t budget = std::max(stream_->budget, other.stream_->budget);
    std::vector<ChannelInfo> infos = std::move(channels_);
    for (ChannelInfo& info : other.channels_)
      infos.push_back(std::move(info));
    Dataset both = streamed(std::move(infos), frames_, stream_->shape, joined, budget);
    both.source_ = std::move(source_);
    both.reader_ = std::move(reader_);
    both.notes_ = std::move(notes_);
    for (std::string& note : other.notes_)
      both.notes_.push_back(std::move(note));
    *this = std::move(both);
    return;
  }
  if (stream_)
    readWhole();
  if (other.stream_)
    other.readWhole();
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
  for (std::string& note : other.notes_)
    notes_.push_back(std::move(note));
}

}  // namespace fluxel

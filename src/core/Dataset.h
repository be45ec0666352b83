#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "core/FrameStream.h"
#include "core/Volume.h"

namespace fluxel {

// What the file says about one channel: its name, display colour (RGB in
// [0, 1]) and display range (in voxel values: OME-Zarr's omero window, a
// LUT's limits) when it has them.
struct ChannelInfo {
  ChannelInfo() = default;
  ChannelInfo(std::string name_, std::optional<glm::vec3> color_ = std::nullopt,
              std::optional<glm::dvec2> displayRange_ = std::nullopt)
      : name(std::move(name_)), color(color_), displayRange(displayRange_) {}

  std::string name;
  std::optional<glm::vec3> color;
  std::optional<glm::dvec2> displayRange;
};

// A multi-channel, possibly time-lapse acquisition: channels × frames volumes
// of one extent, type and spacing. A time series may be streamed: it then
// keeps only some time points in memory (resident), within a budget of
// bytes, and reads the others from its files when they are shown.
class Dataset {
 public:
  Dataset();
  Dataset(std::vector<ChannelInfo> channels, std::size_t frames);
  // A streamed series: no time point is resident until shown. It keeps as
  // many as `budget` bytes hold, and always the one shown and the next.
  static Dataset streamed(std::vector<ChannelInfo> channels, std::size_t frames,
                          const FrameShape& shape, std::shared_ptr<const FrameSource> source,
                          std::size_t budget);

  Dataset(Dataset&&) noexcept;
  Dataset& operator=(Dataset&&) noexcept;
  ~Dataset();

  std::size_t channelCount() const { return channels_.size(); }
  std::size_t frameCount() const { return frames_; }
  const std::vector<ChannelInfo>& channels() const { return channels_; }
  std::vector<ChannelInfo>& channels() { return channels_; }

  // The volume of a channel at a time point; throws Error for a time point
  // of a streamed series that is not resident (show it first).
  Volume& volume(std::size_t channel, std::size_t frame = 0);
  const Volume& volume(std::size_t channel, std::size_t frame = 0) const;
  void setVolume(std::size_t channel, std::size_t frame, Volume volume);

  bool isStreamed() const { return stream_ != nullptr; }
  bool isResident(std::size_t frame) const;
  // Makes time point `frame` resident (reading it, or taking it from the
  // loader thread that read it ahead) and starts reading `next` ahead. The
  // time points shown least recently go when the budget is full. Does
  // nothing but check the range for a dataset wholly in memory. Throws
  // Error naming the file when a time point cannot be read.
  void showFrame(std::size_t frame, std::optional<std::size_t> next = std::nullopt);
  // Calls `use` with the volumes of `frame`, one per channel: the resident
  // ones, or ones read for the call and dropped after it.
  void withFrame(std::size_t frame,
                 const std::function<void(const std::vector<const Volume*>&)>& use) const;
  // Bytes of the resident time points, and the budget of a streamed series
  // (0 for one in memory).
  std::size_t residentBytes() const;
  std::size_t frameBudget() const;
  // Time points read from the files since the series opened.
  std::size_t framesRead() const;

  // Properties shared by all volumes, read from the first one.
  VoxelType type() const;
  Extent extent() const;
  glm::dvec3 spacing() const;
  std::string unit() const;
  // Sets spacing (and unit when not empty) on every volume.
  void setSpacing(const glm::dvec3& spacing, const std::string& unit = {});

  // Bytes of every volume: of the whole series, resident or not.
  std::size_t byteSize() const;

  // Where the data came from and which reader read it (e.g. "tiff/imagej").
  const std::string& source() const { return source_; }
  void setSource(std::string source) { source_ = std::move(source); }
  const std::string& reader() const { return reader_; }
  void setReader(std::string reader) { reader_ = std::move(reader); }
  // The image of a file holding several (a CZI scene, a LIF image), as
  // Reader::listSeries names it; empty for files of one image.
  const std::string& series() const { return series_; }
  void setSeries(std::string series) { series_ = std::move(series); }
  // A coarser level of a pyramid: the spacing of its finest level. The
  // renderers measure opacity against it (FrameRequest::opacitySpacing),
  // so that every level looks alike. Unset for data at their own finest.
  const std::optional<glm::dvec3>& finestSpacing() const { return finestSpacing_; }
  void setFinestSpacing(const glm::dvec3& spacing) { finestSpacing_ = spacing; }
  // A box of a pyramid's level rather than all of it: a view zoomed in on a
  // level too large to hold reads only what it shows (scene/ViewDetail.h).
  // The level's extent, and where the box's voxel 0 lies in it. The scene
  // places the box where it lies in the whole (WorldFrame.h, placementOf)
  // and frames the whole. Unset for data that hold all of their level.
  struct LevelBox {
    Extent whole{};
    Extent origin{};
    bool operator==(const LevelBox&) const = default;
  };
  const std::optional<LevelBox>& levelBox() const { return levelBox_; }
  void setLevelBox(const LevelBox& box) { levelBox_ = box; }
  // The extent of the whole level: the level box's, else the data's own.
  Extent wholeExtent() const { return levelBox_ ? levelBox_->whole : extent(); }
  // What the reader made of the source that a user should know, e.g. what a
  // salvaged read of a truncated file left out (ReadOptions::salvage):
  // "salvaged: 8 of 24 planes (time point 1 of 3); …". Empty for a file read whole.
  const std::vector<std::string>& notes() const { return notes_; }
  void addNote(std::string note) { notes_.push_back(std::move(note)); }

  // Appends the channels of `other` (same extent, type and frames). Two
  // streamed series stream together; a streamed one joined to one in memory
  // is read whole first.
  void appendChannels(Dataset&& other);

 private:
  struct Stream;
  void placeFrame(std::size_t frame, std::vector<Volume> volumes);
  void readWhole();

  std::vector<ChannelInfo> channels_;
  std::size_t frames_ = 0;
  std::vector<Volume> volumes_;  // frame-major: volumes_[frame * channels + channel]
  std::string source_;
  std::string reader_;
  std::string series_;
  std::optional<glm::dvec3> finestSpacing_;
  std::optional<LevelBox> levelBox_;
  std::vector<std::string> notes_;
  std::unique_ptr<Stream> stream_;
};

}  // namespace fluxel

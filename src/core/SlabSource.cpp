#include "core/SlabSource.h"

#include <algorithm>
#include <cstring>

#include "core/Error.h"

namespace fluxel {
namespace {

class DatasetSlabs final : public SlabSource {
 public:
  explicit DatasetSlabs(Dataset dataset) : dataset_(std::move(dataset)) {}

  std::vector<Volume> readSlab(std::size_t frame, std::size_t z0, std::size_t z1) const override {
    const Extent e = dataset_.extent();
    if (frame >= dataset_.frameCount() || z0 >= z1 || z1 > e.z)
      throw Error(ErrorCode::InvalidArgument, dataset_.source(),
                  "planes " + std::to_string(z0) + " to " + std::to_string(z1) + " of time point " +
                      std::to_string(frame + 1) + " are outside the series");
    std::vector<Volume> slab;
    for (std::size_t c = 0; c < dataset_.channelCount(); ++c) {
      const Volume& v = dataset_.volume(c, frame);
      Volume part = Volume::allocate(v.type(), {e.x, e.y, z1 - z0});
      part.setSpacing(v.spacing());
      part.setUnit(v.unit());
      const std::size_t plane = e.x * e.y * bytesPerVoxel(v.type());
      std::memcpy(part.bytes().data(), v.bytes().data() + z0 * plane, (z1 - z0) * plane);
      slab.push_back(std::move(part));
    }
    return slab;
  }

 private:
  Dataset dataset_;
};

}  // namespace

SlabSeries slabsOf(Dataset dataset) {
  if (dataset.isStreamed())
    throw Error(ErrorCode::InvalidArgument, dataset.source(),
                "a streamed series has no slabs in memory");
  SlabSeries series;
  series.shape = {dataset.type(), dataset.extent(), dataset.spacing(), dataset.unit(),
                  dataset.channelCount()};
  series.frames = dataset.frameCount();
  series.channels = dataset.channels();
  series.source = dataset.source();
  series.reader = dataset.reader();
  series.notes = dataset.notes();
  series.streamed = false;
  series.slabs = std::make_shared<DatasetSlabs>(std::move(dataset));
  return series;
}

}  // namespace fluxel

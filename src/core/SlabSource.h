#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "core/Dataset.h"
#include "core/FrameStream.h"

namespace fluxel {

// Reads a series slab by slab: the planes [z0, z1) of one time point, for
// work that walks a dataset once and must not hold it (fluxel convert).
// Called from one thread at a time.
class SlabSource {
 public:
  virtual ~SlabSource() = default;
  // One volume per channel, of the series' type, `z1 - z0` planes deep,
  // with the series' spacing and unit; throws Error naming the file.
  virtual std::vector<Volume> readSlab(std::size_t frame, std::size_t z0, std::size_t z1) const = 0;
};

// A series opened for reading in slabs: its header, and where the voxels
// come from.
struct SlabSeries {
  FrameShape shape;
  std::size_t frames = 1;
  std::vector<ChannelInfo> channels;
  std::string source;  // the file, folder or generator, as Dataset::source
  std::string reader;  // as Dataset::reader
  std::vector<std::string> notes;
  std::shared_ptr<const SlabSource> slabs;
  // True when the slabs are read from the file as asked; false when the
  // whole series was read into memory first (a reader that cannot read
  // planes alone).
  bool streamed = true;
};

// A series already in memory, as slabs (copies of its planes). The dataset
// must hold every time point (not a streamed one).
SlabSeries slabsOf(Dataset dataset);

}  // namespace fluxel

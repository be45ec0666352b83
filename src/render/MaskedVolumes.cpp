#include "render/MaskedVolumes.h"

#include <cstring>
#include <iterator>
#include <new>
#include <string>

#include "core/Error.h"
#include "core/Parallel.h"

namespace fluxel {

void maskVolume(const Volume& volume, const Volume& keep, Volume& out) {
  if (keep.type() != VoxelType::UInt8 || !(keep.extent() == volume.extent())) {
    throw Error(ErrorCode::InvalidArgument,
                "a channel's mask must be an 8-bit volume of the channel's extent");
  }
  if (out.empty() || out.type() != volume.type() || !(out.extent() == volume.extent())) {
    try {
      out = Volume::allocate(volume.type(), volume.extent());
    } catch (const std::bad_alloc&) {
      throw Error(ErrorCode::TooLarge, "not enough memory for a culled copy of a channel (" +
                                           std::to_string(volume.byteSize() >> 20) + " MiB)");
    }
  }
  out.setSpacing(volume.spacing());
  out.setUnit(volume.unit());
  const Extent e = volume.extent();
  const std::size_t slice = e.x * e.y;
  const std::size_t bytes = bytesPerVoxel(volume.type());
  const std::uint8_t* k = reinterpret_cast<const std::uint8_t*>(keep.bytes().data());
  const std::byte* in = volume.bytes().data();
  std::byte* o = out.bytes().data();
  parallelFor(0, e.z, 0, [&](std::size_t z) {
    for (std::size_t i = z * slice; i < (z + 1) * slice; ++i) {
      if (k[i] != 0)
        std::memcpy(o + i * bytes, in + i * bytes, bytes);
      else
        std::memset(o + i * bytes, 0, bytes);
    }
  });
  out.markModified();
}

FrameRequest MaskedVolumes::substitute(const FrameRequest& request) {
  ++frame_;
  const auto now = Clock::now();
  FrameRequest out = request;
  for (RenderChannel& c : out.channels) {
    if (!c.keep || !c.volume)
      continue;
    Entry& e = entries_[{c.volume->id(), c.keep->id()}];
    if (!e.copy) {
      e.copy = std::make_unique<Volume>();
      e.volumeVersion = c.volume->version() + 1;  // stale
    }
    if (e.volumeVersion != c.volume->version() || e.keepVersion != c.keep->version() ||
        e.copy->empty()) {
      maskVolume(*c.volume, *c.keep, *e.copy);
      e.volumeVersion = c.volume->version();
      e.keepVersion = c.keep->version();
    }
    e.lastFrame = frame_;
    e.lastUse = now;
    c.volume = e.copy.get();
    c.keep = nullptr;
  }
  for (auto it = entries_.begin(); it != entries_.end();) {
    const bool old =
        frame_ - it->second.lastFrame > 16 && now - it->second.lastUse > std::chrono::seconds(30);
    it = old ? entries_.erase(it) : std::next(it);
  }
  return out;
}

}  // namespace fluxel

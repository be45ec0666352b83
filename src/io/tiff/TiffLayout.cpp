#include "io/tiff/TiffLayout.h"

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <string>
#include <vector>

#include "core/Parallel.h"
#include "io/MemoryBudget.h"
#include "io/tiff/TiffPage.h"

namespace fluxel::tiff {

namespace {

std::string planeName(const PlaneRef& p) {
  return "channel " + std::to_string(p.channel + 1) + ", z " + std::to_string(p.z + 1) +
         ", frame " + std::to_string(p.frame + 1);
}

void checkCoverage(const TiffFile& file, const TiffLayout& layout) {
  const std::size_t expected = layout.channels * layout.extent.z * layout.frames;
  if (layout.planes.size() != expected) {
    file.fail(ErrorCode::Inconsistent, "metadata declares " + std::to_string(expected) +
                                           " planes but " + std::to_string(layout.planes.size()) +
                                           " were found");
  }
  std::vector<bool> seen(expected, false);
  for (const PlaneRef& p : layout.planes) {
    if (p.channel >= layout.channels || p.z >= layout.extent.z || p.frame >= layout.frames) {
      file.fail(ErrorCode::Inconsistent,
                "a page maps outside the declared size (" + planeName(p) + ")");
    }
    const std::size_t i = (p.frame * layout.extent.z + p.z) * layout.channels + p.channel;
    if (seen[i])
      file.fail(ErrorCode::Inconsistent, "two pages hold " + planeName(p));
    seen[i] = true;
  }
}

// Reads raw planes that follow each other from a byte offset (ImageJ's layout
// for large stacks). The data are uncompressed, in the file's byte order.
// Counts planes read on any thread; the first thread reports to the
// caller's progress callback and stops every thread when it says so.
class PlaneProgress {
 public:
  PlaneProgress(const ReadOptions& options, std::size_t total)
      : callback_(options.progress), total_(std::max<std::size_t>(total, 1)) {}
  void planeDone(const TiffFile& file, bool reporter) {
    const std::size_t n = done_.fetch_add(1) + 1;
    if (reporter && callback_ && !callback_(static_cast<double>(n) / static_cast<double>(total_)))
      stopped_ = true;
    if (stopped_)
      throw Error(ErrorCode::Cancelled, file.path(), "loading was cancelled");
  }

 private:
  const std::function<bool(double)>& callback_;
  std::size_t total_;
  std::atomic<std::size_t> done_{0};
  std::atomic<bool> stopped_{false};
};

void readContiguous(TiffFile& file, const TiffLayout& layout, Dataset& dataset,
                    PlaneProgress& progress) {
  const std::size_t planeBytes = layout.extent.x * layout.extent.y * bytesPerVoxel(layout.type);
  const std::uint64_t offset = *layout.contiguousOffset;
  requireFileSize(file.path(), offset + planeBytes * layout.planes.size());
  std::ifstream in(file.path(), std::ios::binary);
  in.seekg(static_cast<std::streamoff>(offset));
  const bool swap = TIFFIsByteSwapped(file.get()) != 0;
  for (const PlaneRef& p : layout.planes) {
    Volume& v = dataset.volume(p.channel, p.frame);
    std::byte* dst = v.bytes().data() + p.z * planeBytes;
    in.read(reinterpret_cast<char*>(dst), static_cast<std::streamsize>(planeBytes));
    if (!in)
      file.fail(ErrorCode::Truncated, "the file ends inside " + planeName(p));
    if (swap && layout.type == VoxelType::UInt16) {
      TIFFSwabArrayOfShort(reinterpret_cast<uint16_t*>(dst), planeBytes / 2);
    } else if (swap && layout.type == VoxelType::Float32) {
      TIFFSwabArrayOfFloat(reinterpret_cast<float*>(dst), planeBytes / 4);
    }
    progress.planeDone(file, true);
  }
}

// Decodes planes [begin, end) of the layout (ordered by page); a range may
// start inside a page's group of planes only at a page boundary, which the
// caller ensures by splitting at page changes.
void readPages(TiffFile& file, const TiffLayout& layout, Dataset& dataset, std::size_t begin,
               std::size_t end, PlaneProgress& progress, bool reporter) {
  const Extent e = layout.extent;
  const std::size_t planeBytes = e.x * e.y * bytesPerVoxel(layout.type);
  // Start at a page boundary: skip planes that share the page of the one before.
  while (begin > 0 && begin < end && layout.planes[begin].page == layout.planes[begin - 1].page)
    ++begin;
  while (end < layout.planes.size() && end > 0 &&
         layout.planes[end].page == layout.planes[end - 1].page)
    ++end;
  std::vector<std::byte*> destinations;
  for (std::size_t i = begin; i < end;) {
    const tdir_t pageIndex = layout.planes[i].page;
    file.setDirectory(pageIndex);
    const PageInfo page = readPageInfo(file);
    if (page.width != e.x || page.height != e.y || pageVoxelType(file, page) != layout.type) {
      file.fail(ErrorCode::Inconsistent,
                "page " + std::to_string(pageIndex + 1) + " is " + std::to_string(page.width) +
                    "×" + std::to_string(page.height) + " " +
                    std::string(toString(pageVoxelType(file, page))) + ", the first page is " +
                    std::to_string(e.x) + "×" + std::to_string(e.y) + " " +
                    std::string(toString(layout.type)));
    }
    checkCompressedClaim(file, page);
    destinations.assign(page.samplesPerPixel, nullptr);
    for (; i < end && layout.planes[i].page == pageIndex; ++i) {
      const PlaneRef& p = layout.planes[i];
      if (p.sample >= page.samplesPerPixel) {
        file.fail(ErrorCode::Inconsistent, "page " + std::to_string(pageIndex + 1) +
                                               " has no sample " + std::to_string(p.sample + 1));
      }
      destinations[p.sample] = dataset.volume(p.channel, p.frame).bytes().data() + p.z * planeBytes;
    }
    readPlanes(file, page, layout.type, destinations);
    progress.planeDone(file, reporter);
  }
}

}  // namespace

std::vector<ChannelInfo> channelNames(const TiffLayout& layout) {
  std::vector<ChannelInfo> infos = layout.channelInfo;
  infos.resize(layout.channels);
  for (std::size_t c = 0; c < infos.size(); ++c) {
    if (infos[c].name.empty())
      infos[c].name = "Channel " + std::to_string(c + 1);
  }
  return infos;
}

void checkLayout(const TiffFile& file, const TiffLayout& layout) {
  checkCoverage(file, layout);
}

void checkFirstPageClaim(TiffFile& file, const TiffLayout& layout) {
  if (layout.planes.empty() || layout.contiguousOffset)
    return;  // raw planes are not compressed
  file.setDirectory(layout.planes.front().page);
  checkCompressedClaim(file, readPageInfo(file));
}

std::optional<TiffLayout> slabLayout(const TiffLayout& layout, std::size_t frame, std::size_t z0,
                                     std::size_t z1) {
  TiffLayout one = layout;
  one.frames = 1;
  one.extent.z = z1 - z0;
  one.planes.clear();
  std::optional<std::size_t> first;
  std::size_t last = 0;
  for (std::size_t i = 0; i < layout.planes.size(); ++i) {
    PlaneRef p = layout.planes[i];
    if (p.frame != frame || p.z < z0 || p.z >= z1)
      continue;
    if (!first)
      first = i;
    last = i;
    p.frame = 0;
    p.z -= z0;
    one.planes.push_back(p);
  }
  if (!first)
    return std::nullopt;
  if (layout.contiguousOffset) {
    if (last - *first + 1 != one.planes.size())
      return std::nullopt;  // interleaved with other time points or planes
    const std::size_t planeBytes = layout.extent.x * layout.extent.y * bytesPerVoxel(layout.type);
    one.contiguousOffset = *layout.contiguousOffset + *first * planeBytes;
  }
  return one;
}

std::optional<TiffLayout> frameLayout(const TiffLayout& layout, std::size_t frame) {
  return slabLayout(layout, frame, 0, layout.extent.z);
}

Dataset readLayout(TiffFile& file, const TiffLayout& layout, const ReadOptions& options) {
  checkCoverage(file, layout);
  checkFirstPageClaim(file, layout);
  const Extent e = layout.extent;
  checkedByteCount(file.path(),
                   {e.x, e.y, e.z, layout.channels, layout.frames, bytesPerVoxel(layout.type)},
                   options);

  Dataset dataset(channelNames(layout), layout.frames);
  for (std::size_t t = 0; t < layout.frames; ++t) {
    for (std::size_t c = 0; c < layout.channels; ++c) {
      Volume v = Volume::allocate(layout.type, e);
      v.setSpacing(layout.spacing);
      v.setUnit(layout.unit);
      dataset.setVolume(c, t, std::move(v));
    }
  }
  dataset.setReader(layout.flavour);
  dataset.setSource(file.path().string());

  PlaneProgress progress(options, layout.planes.size());
  if (layout.contiguousOffset) {
    readContiguous(file, layout, dataset, progress);
    return dataset;
  }

  // Two halves of the pages on two threads, each with its own libtiff
  // handle: the kernel's zeroing of fresh pages and the copy out of the page
  // cache then run on both cores.
  const std::size_t threads = resolveThreads(options.threads, layout.planes.size() / 64 + 1);
  parallelFor(0, threads, static_cast<unsigned>(threads), [&](std::size_t part) {
    const std::size_t begin = layout.planes.size() * part / threads;
    const std::size_t end = layout.planes.size() * (part + 1) / threads;
    if (part == 0) {
      readPages(file, layout, dataset, begin, end, progress, true);
    } else {
      TiffFile own(file.path(), "rm");
      readPages(own, layout, dataset, begin, end, progress, false);
    }
  });
  return dataset;
}

namespace {

// "time point 1" or "time points 1–3".
std::string countedRange(const char* one, const char* many, std::size_t last) {
  return last == 1 ? std::string(one) + " 1" : std::string(many) + " 1–" + std::to_string(last);
}

std::size_t saturatingProduct(std::initializer_list<std::size_t> factors) {
  std::size_t product = 1;
  for (std::size_t f : factors) {
    if (__builtin_mul_overflow(product, f, &product))
      return SIZE_MAX;
  }
  return product;
}

}  // namespace

std::string salvageLayout(const TiffFile& file, TiffLayout& layout, std::size_t completePages,
                          std::uint64_t fileSize, const std::string& why) {
  const std::size_t channels = layout.channels, depth = layout.extent.z, frames = layout.frames;
  if (channels == 0 || depth == 0 || frames == 0) {
    throw Error(ErrorCode::Truncated, file.path(),
                why + "; the file declares no planes (" + std::to_string(channels) + " × " +
                    std::to_string(depth) + " × " + std::to_string(frames) +
                    " channels × z planes × time points), so nothing can be salvaged");
  }
  const std::size_t planeBytes = layout.extent.x * layout.extent.y * bytesPerVoxel(layout.type);
  std::vector<PlaneRef> readable;
  std::vector<std::size_t> linear;
  for (std::size_t i = 0; i < layout.planes.size(); ++i) {
    const PlaneRef& p = layout.planes[i];
    bool inFile = p.page < completePages;
    if (layout.contiguousOffset) {
      const std::uint64_t start = *layout.contiguousOffset;
      inFile = planeBytes > 0 && start <= fileSize && i + 1 <= (fileSize - start) / planeBytes;
    }
    if (!inFile || p.channel >= channels || p.z >= depth || p.frame >= frames)
      continue;
    std::size_t index = 0;
    if (__builtin_mul_overflow(p.frame, depth, &index) ||
        __builtin_add_overflow(index, p.z, &index) ||
        __builtin_mul_overflow(index, channels, &index) ||
        __builtin_add_overflow(index, p.channel, &index))
      continue;
    readable.push_back(p);
    linear.push_back(index);
  }
  // The planes from the first on without a gap, in the order time point,
  // z, channel (channel fastest).
  std::sort(linear.begin(), linear.end());
  linear.erase(std::unique(linear.begin(), linear.end()), linear.end());
  std::size_t leading = 0;
  while (leading < linear.size() && linear[leading] == leading)
    ++leading;

  const std::size_t perFrame = saturatingProduct({channels, depth});
  const std::size_t declared = saturatingProduct({channels, depth, frames});
  std::string kept;
  std::vector<PlaneRef> planes;
  if (leading >= perFrame) {
    const std::size_t keptFrames = leading / perFrame;
    for (const PlaneRef& p : readable) {
      if (p.frame < keptFrames)
        planes.push_back(p);
    }
    layout.frames = keptFrames;
    kept = countedRange("time point", "time points", keptFrames) + " of " + std::to_string(frames);
  } else {
    const std::size_t keptZ = leading / channels;
    if (keptZ == 0) {
      throw Error(ErrorCode::Truncated, file.path(),
                  why +
                      "; not one z plane of every channel is readable, so nothing can be "
                      "salvaged");
    }
    for (const PlaneRef& p : readable) {
      if (p.frame == 0 && p.z < keptZ)
        planes.push_back(p);
    }
    layout.extent.z = keptZ;
    layout.frames = 1;
    kept = countedRange("z plane", "z planes", keptZ) + " of " + std::to_string(depth);
    if (frames > 1)
      kept += " of time point 1 of " + std::to_string(frames);
  }
  layout.planes = std::move(planes);
  layout.missing.clear();
  const std::string count = std::to_string(layout.planes.size());
  if (layout.flavour == "tiff") {
    // A plain stack: its size is only what the pages say, which is all there is.
    return "salvaged: " + count + (layout.planes.size() == 1 ? " plane" : " planes") +
           ", read as a plain stack; " + why;
  }
  const std::string of = declared == SIZE_MAX ? "" : " of " + std::to_string(declared);
  return "salvaged: " + count + of + " planes (" + kept + "); " + why;
}

std::optional<ResolutionSpacing> spacingFromResolution(float xRes, float yRes,
                                                       std::uint16_t resolutionUnit) {
  if (!(xRes > 0.0f) || !(yRes > 0.0f))
    return std::nullopt;
  ResolutionSpacing s;
  double toMicron = 1.0;
  if (resolutionUnit == RESUNIT_INCH) {
    toMicron = 25400.0;
  } else if (resolutionUnit == RESUNIT_CENTIMETER) {
    toMicron = 10000.0;
  }
  s.x = toMicron / xRes;
  s.y = toMicron / yRes;
  s.unit = resolutionUnit == RESUNIT_NONE ? "" : "µm";
  return s;
}

std::string normalizeUnit(std::string unit) {
  const std::string trimmed = unit;
  static const char* const micron[] = {"micron", "microns", "um",        "\\u00B5m", "\\u00b5m",
                                       "µm",     "\xB5m",   "\xC2\xB5m", "μm"};
  for (const char* m : micron) {
    if (trimmed == m)
      return "µm";
  }
  return unit;
}

}  // namespace fluxel::tiff

// A stack stored as one single-plane TIFF per z position, as microscopes and
// pipelines often write: a folder of planes, a folder with one subfolder of
// planes per channel, or a file pattern such as "stack/z*.tif".
#include <fnmatch.h>
#include <algorithm>
#include <cctype>
#include <memory>
#include <string>
#include <vector>

#include "io/MemoryBudget.h"
#include "io/ReaderRegistry.h"
#include "io/Readers.h"
#include "io/tiff/TiffLayout.h"
#include "io/tiff/TiffPage.h"
#include "io/tiff/TiffStructure.h"

namespace fluxel {

namespace {

namespace fs = std::filesystem;

bool isTiffName(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext == ".tif" || ext == ".tiff";
}

// Orders "z2.tif" before "z10.tif": digit runs compare as numbers.
bool naturalLess(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) &&
        std::isdigit(static_cast<unsigned char>(b[j]))) {
      std::size_t ie = i, je = j;
      while (ie < a.size() && std::isdigit(static_cast<unsigned char>(a[ie])))
        ++ie;
      while (je < b.size() && std::isdigit(static_cast<unsigned char>(b[je])))
        ++je;
      const std::string na = a.substr(i, ie - i), nb = b.substr(j, je - j);
      const std::string ta = na.substr(std::min(na.find_first_not_of('0'), na.size()));
      const std::string tb = nb.substr(std::min(nb.find_first_not_of('0'), nb.size()));
      if (ta.size() != tb.size())
        return ta.size() < tb.size();
      if (ta != tb)
        return ta < tb;
      i = ie;
      j = je;
    } else {
      if (a[i] != b[j])
        return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

std::vector<fs::path> sortedPlanes(const fs::path& folder, const std::string& pattern) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    if (!entry.is_regular_file())
      continue;
    const std::string name = entry.path().filename().string();
    if (name.empty() || name[0] == '.')
      continue;
    const bool match =
        pattern.empty() ? isTiffName(entry.path()) : fnmatch(pattern.c_str(), name.c_str(), 0) == 0;
    if (match)
      files.push_back(entry.path());
  }
  if (ec)
    throw Error(ErrorCode::Unreadable, folder, "cannot list the folder: " + ec.message());
  std::sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) {
    return naturalLess(a.filename().string(), b.filename().string());
  });
  return files;
}

std::vector<fs::path> channelFolders(const fs::path& folder) {
  std::vector<fs::path> dirs;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    if (entry.is_directory() && !sortedPlanes(entry.path(), {}).empty())
      dirs.push_back(entry.path());
  }
  std::sort(dirs.begin(), dirs.end(), [](const fs::path& a, const fs::path& b) {
    return naturalLess(a.filename().string(), b.filename().string());
  });
  return dirs;
}

struct Sequence {
  std::vector<std::vector<fs::path>> channels;  // files per channel, z order
  std::vector<std::string> names;
};

Sequence findSequence(const fs::path& path) {
  Sequence seq;
  if (isFilePattern(path)) {
    const fs::path folder = path.has_parent_path() ? path.parent_path() : fs::path(".");
    if (!fs::is_directory(folder))
      throw Error(ErrorCode::NotFound, folder, "no such folder");
    seq.channels.push_back(sortedPlanes(folder, path.filename().string()));
    seq.names.push_back(folder.filename().string());
    if (seq.channels[0].empty())
      throw Error(ErrorCode::NotFound, path, "no file matches the pattern");
    return seq;
  }
  std::vector<fs::path> planes = sortedPlanes(path, {});
  if (!planes.empty()) {
    seq.channels.push_back(std::move(planes));
    seq.names.push_back(path.filename().string());
    return seq;
  }
  for (const fs::path& dir : channelFolders(path)) {
    seq.channels.push_back(sortedPlanes(dir, {}));
    seq.names.push_back(dir.filename().string());
  }
  if (seq.channels.empty()) {
    throw Error(ErrorCode::UnknownFormat, path, "the folder holds no TIFF planes");
  }
  return seq;
}

class PlaneSequenceReader final : public Reader {
 public:
  std::string_view name() const override { return "tiff-planes"; }
  bool probe(const ProbeInput& input) const override {
    return input.isDirectory || isFilePattern(input.path);
  }

  Dataset read(const fs::path& path, const ReadOptions& options) const override {
    const Sequence seq = findSequence(path);
    const std::size_t depth = seq.channels[0].size();
    for (std::size_t c = 1; c < seq.channels.size(); ++c) {
      if (seq.channels[c].size() != depth) {
        throw Error(ErrorCode::Inconsistent, path,
                    "channel folder " + seq.names[c] + " holds " +
                        std::to_string(seq.channels[c].size()) + " planes, " + seq.names[0] +
                        " holds " + std::to_string(depth));
      }
    }
    // The first plane decides size, type and xy spacing; every other plane
    // must agree with it.
    tiff::TiffFile firstFile(seq.channels[0][0], "rm");
    const tiff::PageInfo first = tiff::readPageInfo(firstFile);
    const VoxelType type = tiff::pageVoxelType(firstFile, first);
    const Extent extent{first.width, first.height, depth};
    checkedByteCount(path, {extent.x, extent.y, extent.z, seq.channels.size(), bytesPerVoxel(type)},
                     options);
    glm::dvec3 spacing{1.0};
    std::string unit;
    if (auto res = tiff::spacingFromResolution(first.xResolution, first.yResolution,
                                               first.resolutionUnit)) {
      spacing = {res->x, res->y, 1.0};
      unit = res->unit;
    }

    std::vector<ChannelInfo> infos;
    for (const std::string& n : seq.names)
      infos.push_back({n, std::nullopt});
    Dataset dataset(std::move(infos), 1);
    const std::size_t planeBytes = first.planeBytes(type);
    for (std::size_t c = 0; c < seq.channels.size(); ++c) {
      Volume v = Volume::allocate(type, extent);
      v.setSpacing(spacing);
      v.setUnit(unit);
      for (std::size_t z = 0; z < depth; ++z) {
        const fs::path& plane = seq.channels[c][z];
        // A plane cut short is an error, as in a stack of pages; libtiff
        // alone would take what is left, or allocate what a damaged strip
        // size claims.
        if (const tiff::TiffStructure structure = tiff::scanStructure(plane); structure.problem)
          throw Error(ErrorCode::Truncated, plane, *structure.problem);
        tiff::TiffFile file(plane, "rm");
        const tiff::PageInfo page = tiff::readPageInfo(file);
        tiff::checkCompressedClaim(file, page);
        if (page.width != first.width || page.height != first.height ||
            tiff::pageVoxelType(file, page) != type) {
          file.fail(ErrorCode::Inconsistent,
                    "plane differs in size or type from " + seq.channels[0][0].filename().string());
        }
        std::vector<std::byte*> destinations(page.samplesPerPixel, nullptr);
        destinations[0] = v.bytes().data() + z * planeBytes;
        tiff::readPlanes(file, page, type, destinations);
      }
      dataset.setVolume(c, 0, std::move(v));
    }
    dataset.setSource(path.string());
    return dataset;
  }
};

}  // namespace

std::optional<fs::path> planeSequenceOf(const std::vector<fs::path>& files) {
  if (files.size() < 2)
    return std::nullopt;
  const fs::path folder = files.front().parent_path();
  std::vector<std::string> names;
  for (const fs::path& f : files) {
    std::error_code ec;
    if (f.parent_path() != folder || !isTiffName(f) || !fs::is_regular_file(f, ec))
      return std::nullopt;
    try {
      tiff::TiffFile file(f, "rm");
      if (file.directoryCount() != 1)
        return std::nullopt;  // a stack of its own: a channel
    } catch (const Error&) {
      return std::nullopt;  // not a TIFF after all: the readers will say so
    }
    names.push_back(f.filename().string());
  }
  std::sort(names.begin(), names.end());
  auto same = [&](const std::vector<fs::path>& found) {
    std::vector<std::string> got;
    for (const fs::path& f : found)
      got.push_back(f.filename().string());
    std::sort(got.begin(), got.end());
    return got == names;
  };
  if (same(sortedPlanes(folder, {})))
    return folder;
  // A pattern from what the names share at both ends.
  std::string prefix = names.front(), suffix = names.front();
  for (const std::string& n : names) {
    std::size_t i = 0;
    while (i < prefix.size() && i < n.size() && prefix[i] == n[i])
      ++i;
    prefix.resize(i);
    std::size_t j = 0;
    while (j < suffix.size() && j < n.size() &&
           suffix[suffix.size() - 1 - j] == n[n.size() - 1 - j])
      ++j;
    suffix = suffix.substr(suffix.size() - j);
  }
  const std::size_t shortest =
      std::min_element(names.begin(), names.end(), [](const auto& a, const auto& b) {
        return a.size() < b.size();
      })->size();
  if (prefix.size() + suffix.size() > shortest)
    suffix = suffix.substr(prefix.size() + suffix.size() - shortest);
  const std::string pattern = prefix + "*" + suffix;
  if (pattern.find_first_of("?[") == std::string::npos && same(sortedPlanes(folder, pattern)))
    return folder / pattern;
  throw Error(ErrorCode::InvalidArgument, folder,
              "the " + std::to_string(files.size()) +
                  " selected planes are only some of the folder's: select every plane of the "
                  "stack, or open the folder");
}

std::unique_ptr<Reader> makePlaneSequenceReader() {
  return std::make_unique<PlaneSequenceReader>();
}

}  // namespace fluxel

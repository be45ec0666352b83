#include "io/ReaderRegistry.h"

#include <atomic>

#include <algorithm>
#include <array>
#include <cctype>
#include <cstring>
#include <fstream>
#include <span>
#include <string>
#include <string_view>
#include <system_error>

#include "core/Error.h"
#include "io/MemoryBudget.h"
#include "io/Readers.h"

namespace fluxel {

ReaderRegistry::ReaderRegistry() {
  readers_.push_back(makeTiffReader());
  readers_.push_back(makeNrrdReader());
  readers_.push_back(makeCziReader());
  readers_.push_back(makeLifReader());
  readers_.push_back(makeNd2Reader());
  readers_.push_back(makeZarrReader());
  readers_.push_back(makePlaneSequenceReader());
}

const ReaderRegistry& ReaderRegistry::instance() {
  static const ReaderRegistry registry;
  return registry;
}

bool isFilePattern(const std::filesystem::path& path) {
  return path.filename().string().find_first_of("*?") != std::string::npos;
}

namespace {

bool startsWith(std::span<const std::byte> head, std::string_view magic) {
  return head.size() >= magic.size() && std::memcmp(head.data(), magic.data(), magic.size()) == 0;
}

std::string lowerExtension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// What a file that no reader takes is, and what the user can do about it.
std::string describeUnreadable(const std::filesystem::path& path, std::span<const std::byte> head) {
  const std::string ext = lowerExtension(path);
  const std::string volumes =
      "Fluxel opens volumes from TIFF (ImageJ, OME, LSM), NRRD, Zeiss CZI, Leica LIF, Nikon ND2, "
      "OME-Zarr and folders of TIFF planes";
  auto mesh = [&](const std::string& kind) {
    return "this is " + kind + " (polygon data), not a volume. " + volumes +
           "; open a mesh with a volume to show it inside: File > Open Mesh in the viewer, or "
           "fluxel render DATA --mesh FILE";
  };
  auto vendor = [&](const std::string& kind) {
    return "this is " + kind + ", which this version cannot read. " + volumes +
           ": export the file as OME-TIFF (Fiji: Bio-Formats, then Save As OME-TIFF)";
  };
  if (startsWith(head, "ply\n") || startsWith(head, "ply\r"))
    return mesh("a PLY mesh");
  if (startsWith(head, "# HyperSurface"))
    return mesh("an Amira HyperSurface mesh");
  if (startsWith(head, "glTF") || ext == ".gltf" || ext == ".glb")
    return mesh("a glTF mesh");
  if (ext == ".stl")
    return mesh("an STL mesh");
  if (ext == ".obj")
    return mesh("a Wavefront OBJ mesh");
  if (startsWith(head, "# AmiraMesh") || ext == ".am")
    return vendor("an AmiraMesh file");
  if (ext == ".czi")
    return "the file is named .czi but does not start as a Zeiss CZI file does (ZISRAWFILE)";
  if (ext == ".nd2")
    return "the file is named .nd2 but is no Nikon ND2 file this version reads (ND2 v3, the "
           "chunk-map format; export older JPEG 2000 files as OME-TIFF from NIS-Elements)";
  if (ext == ".lif")
    return "the file is named .lif but does not start as a Leica LIF file does";
  if (ext == ".oib" || ext == ".oif")
    return vendor("an Olympus FluoView file");
  if (startsWith(head, "\x89PNG") || startsWith(head, "\xff\xd8\xff"))
    return "this is a 2D picture (PNG or JPEG), not a volume. " + volumes;
  return "the content is none that Fluxel reads. " + volumes;
}

}  // namespace

const Reader& ReaderRegistry::readerFor(const std::filesystem::path& path) const {
  ProbeInput input{path, false, {}};
  std::array<std::byte, 512> head{};
  std::error_code ec;
  if (!isFilePattern(path)) {
    const auto status = std::filesystem::status(path, ec);
    if (ec || !std::filesystem::exists(status)) {
      throw Error(ErrorCode::NotFound, path, "no such file or folder");
    }
    input.isDirectory = std::filesystem::is_directory(status);
    if (!input.isDirectory) {
      std::ifstream file(path, std::ios::binary);
      if (!file)
        throw Error(ErrorCode::Unreadable, path, "cannot open the file for reading");
      file.read(reinterpret_cast<char*>(head.data()), head.size());
      input.head = std::span<const std::byte>(head.data(), static_cast<std::size_t>(file.gcount()));
      if (input.head.empty())
        throw Error(ErrorCode::Truncated, path, "the file is empty");
    }
  }
  for (const auto& reader : readers_) {
    if (reader->probe(input))
      return *reader;
  }
  throw Error(ErrorCode::UnknownFormat, path,
              input.isDirectory ? "the folder holds no image planes that a reader recognises"
                                : describeUnreadable(path, input.head));
}

std::optional<std::vector<std::filesystem::path>> timePointFiles(
    const std::filesystem::path& path) {
  const std::string name = path.filename().string();
  const std::size_t open = name.find('{'),
                    dots = name.find("..", open == std::string::npos ? 0 : open);
  const std::size_t close = name.find('}', dots == std::string::npos ? 0 : dots);
  if (open == std::string::npos || dots == std::string::npos || close == std::string::npos)
    return std::nullopt;
  const std::string first = name.substr(open + 1, dots - open - 1);
  const std::string last = name.substr(dots + 2, close - dots - 2);
  const auto digits = [](const std::string& t) {
    return !t.empty() && t.size() <= 9 &&
           std::all_of(t.begin(), t.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  if (!digits(first) || !digits(last))
    return std::nullopt;
  const long a = std::stol(first), b = std::stol(last);
  if (b < a)
    throw Error(ErrorCode::InvalidArgument, path,
                "the range {" + first + ".." + last + "} is empty");
  if (b - a >= 100000)
    throw Error(ErrorCode::TooLarge, path, "the range names more than 100000 files");
  // Zero-padded to the width of the first number when it has leading zeros.
  const std::size_t width = first.size() > 1 && first[0] == '0' ? first.size() : 0;
  std::vector<std::filesystem::path> files;
  for (long i = a; i <= b; ++i) {
    std::string number = std::to_string(i);
    if (number.size() < width)
      number.insert(0, width - number.size(), '0');
    files.push_back(path.parent_path() / (name.substr(0, open) + number + name.substr(close + 1)));
  }
  return files;
}

namespace {

// A file of a time-point pattern holds one time point.
void requireOneTimePoint(const Dataset& d, const std::filesystem::path& file) {
  if (d.frameCount() != 1)
    throw Error(ErrorCode::Unsupported, file,
                "holds " + std::to_string(d.frameCount()) +
                    " time points; a file pattern of time points needs one in each file");
}

void requireEveryFile(const std::filesystem::path& pattern,
                      const std::vector<std::filesystem::path>& files) {
  for (const auto& f : files) {
    if (!std::filesystem::exists(f))
      throw Error(ErrorCode::NotFound, f,
                  "does not exist (time point " + std::to_string(&f - files.data()) + " of " +
                      pattern.filename().string() + ")");
  }
}

// One file per time point ("t{000..119}.tif"): each a dataset of one time
// point, of one extent, type and channel count, combined in order.
Dataset openTimePoints(const std::filesystem::path& pattern,
                       const std::vector<std::filesystem::path>& files,
                       const ReadOptions& options) {
  requireEveryFile(pattern, files);
  const std::size_t count = files.size();
  std::vector<Dataset> points;
  for (std::size_t t = 0; t < count; ++t) {
    ReadOptions one = options;
    if (options.progress) {
      one.progress = [&, t](double f) {
        return options.progress((static_cast<double>(t) + f) / static_cast<double>(count));
      };
    }
    Dataset d = openDataset(files[t], one);
    requireOneTimePoint(d, files[t]);
    if (t == 0) {
      // All of them, as the first one is: checked before the rest are read.
      checkedByteCount(pattern, {d.byteSize(), count}, options);
    } else if (d.extent() != points[0].extent() || d.type() != points[0].type() ||
               d.channelCount() != points[0].channelCount()) {
      throw Error(ErrorCode::Inconsistent, files[t],
                  "differs from " + files[0].filename().string() +
                      " in size, voxel type or channels; every time point must match");
    }
    points.push_back(std::move(d));
  }
  Dataset dataset(points[0].channels(), count);
  for (std::size_t t = 0; t < count; ++t) {
    for (std::size_t c = 0; c < dataset.channelCount(); ++c)
      dataset.setVolume(c, t, std::move(points[t].volume(c, 0)));
  }
  dataset.setSource(pattern.string());
  dataset.setReader(points[0].reader() + "+time");
  return dataset;
}

// A time point of a file pattern: its own file, read whole.
class TimePointFiles final : public FrameSource {
 public:
  TimePointFiles(std::vector<std::filesystem::path> files, ReadOptions options)
      : files_(std::move(files)), options_(std::move(options)) {
    options_.progress = nullptr;
    options_.streamFrames = false;
  }
  std::vector<Volume> readFrame(std::size_t frame) const override {
    Dataset d = openDataset(files_.at(frame), options_);
    requireOneTimePoint(d, files_[frame]);
    std::vector<Volume> volumes;
    for (std::size_t c = 0; c < d.channelCount(); ++c)
      volumes.push_back(std::move(d.volume(c, 0)));
    return volumes;
  }

 private:
  std::vector<std::filesystem::path> files_;
  ReadOptions options_;
};

// The same, streamed: the first file tells the shape; each time point is
// read when shown, and checked against the first then.
Dataset streamTimePoints(const std::filesystem::path& pattern,
                         const std::vector<std::filesystem::path>& files,
                         const ReadOptions& options, std::size_t budget) {
  requireEveryFile(pattern, files);
  auto source = std::make_shared<TimePointFiles>(files, options);
  ReadOptions first = options;
  first.streamFrames = false;
  Dataset d = openDataset(files[0], first);
  requireOneTimePoint(d, files[0]);
  FrameShape shape{d.type(), d.extent(), d.spacing(), d.unit(), d.channelCount()};
  Dataset dataset = Dataset::streamed(d.channels(), files.size(), shape, source, budget);
  dataset.setSource(pattern.string());
  dataset.setReader(d.reader() + "+time");
  return dataset;
}

std::size_t frameBudgetOf(const ReadOptions& options) {
  return options.frameBudget ? options.frameBudget : defaultFrameBudget();
}

}  // namespace

std::size_t chooseSeries(const std::filesystem::path& file, const ReadOptions& options,
                         const std::vector<std::string>& names) {
  const std::size_t index = options.series.value_or(0);
  if (index < names.size())
    return index;
  std::string list;
  for (std::size_t i = 0; i < names.size() && i < 20; ++i)
    list += (i ? ", " : "") + std::to_string(i) + (names[i].empty() ? "" : " \"" + names[i] + "\"");
  if (names.size() > 20)
    list += ", …";
  throw Error(ErrorCode::InvalidArgument, file,
              "has no series " + std::to_string(index) + ": it holds " +
                  std::to_string(names.size()) + " series" +
                  (names.empty() ? "" : " (" + list + ")") + ", counted from 0");
}

namespace {
std::atomic<std::size_t> detailPixelsSet{0};
}  // namespace

std::size_t defaultDetailPixels() {
  return detailPixelsSet.load();
}

void setDefaultDetailPixels(std::size_t pixels) {
  detailPixelsSet = pixels;
}

std::size_t chooseLevel(const std::filesystem::path& file, const ReadOptions& options,
                        const std::vector<std::size_t>& levelBytes,
                        const std::vector<std::size_t>& levelSides) {
  if (levelBytes.empty())
    throw Error(ErrorCode::Inconsistent, file, "the pyramid has no levels");
  if (options.level) {
    if (*options.level >= levelBytes.size()) {
      throw Error(ErrorCode::InvalidArgument, file,
                  "has no level " + std::to_string(*options.level) + ": its pyramid has " +
                      std::to_string(levelBytes.size()) + " (0 the finest to " +
                      std::to_string(levelBytes.size() - 1) + ")");
    }
    return *options.level;
  }
  const std::size_t limit = options.memoryLimit ? options.memoryLimit : availableMemory();
  const std::size_t detail = options.detailPixels ? options.detailPixels : defaultDetailPixels();
  auto pick = [&](std::size_t bound) -> std::optional<std::size_t> {
    for (std::size_t l = 0; l < levelBytes.size(); ++l) {
      if (levelBytes[l] > bound)
        continue;
      // The finest that fits; with a detail to draw at, coarser while the
      // next level still has it.
      if (detail > 0 && levelSides.size() == levelBytes.size()) {
        while (l + 1 < levelSides.size() && levelSides[l + 1] >= detail)
          ++l;
      }
      return l;
    }
    return std::nullopt;
  };
  // A level to draw takes about 3.5 times its voxels with the renderers'
  // copies: of a quarter of the limit where one fits, else of all of it.
  if (detail > 0) {
    if (const auto l = pick(limit / 4))
      return *l;
  }
  if (const auto l = pick(limit))
    return *l;
  throw Error(ErrorCode::TooLarge, file,
              "not even its coarsest level (" + humanBytes(static_cast<double>(levelBytes.back())) +
                  ") fits the memory limit of " + humanBytes(static_cast<double>(limit)));
}

std::vector<SeriesInfo> listSeries(const std::filesystem::path& path, const ReadOptions& options) {
  if (!std::filesystem::exists(path))
    return {};  // patterns and time-point ranges: one image
  return ReaderRegistry::instance().readerFor(path).listSeries(path, options);
}

Dataset openDataset(const std::filesystem::path& path, const ReadOptions& given) {
  // The limit set for the process (--memory-limit) where none is given, so
  // that the readers' choices (a pyramid's level) follow it too.
  ReadOptions options = given;
  if (!options.memoryLimit)
    options.memoryLimit = defaultMemoryLimit();
  std::optional<Dataset> opened;
  const Reader* reader = nullptr;
  forgetCheckedClaim();
  try {
    if (!std::filesystem::exists(path)) {
      if (const auto files = timePointFiles(path)) {
        if (options.streamFrames && files->size() > 1)
          opened = streamTimePoints(path, *files, options, frameBudgetOf(options));
        else
          opened = openTimePoints(path, *files, options);
      }
    }
    if (!opened) {
      reader = &ReaderRegistry::instance().readerFor(path);
      if ((options.series.value_or(0) > 0 || options.level.value_or(0) > 0) &&
          reader->listSeries(path, options).empty()) {
        throw Error(
            ErrorCode::InvalidArgument, path,
            options.series.value_or(0) > 0
                ? "holds one image: there is no series " + std::to_string(*options.series)
                : "holds one resolution: there is no level " + std::to_string(*options.level));
      }
      if (options.streamFrames)
        opened = reader->openStreamed(path, options, frameBudgetOf(options));
      if (!opened)
        opened = reader->read(path, options);
    }
  } catch (const std::bad_alloc&) {
    throw outOfMemoryError(path, options);
  }
  Dataset dataset = std::move(*opened);
  if (dataset.source().empty())
    dataset.setSource(path.string());
  if (dataset.reader().empty() && reader)
    dataset.setReader(std::string(reader->name()));
  if (options.spacing) {
    const glm::dvec3& s = *options.spacing;
    if (!(s.x > 0 && s.y > 0 && s.z > 0)) {
      throw Error(ErrorCode::InvalidArgument, path, "voxel spacing must be positive");
    }
    dataset.setSpacing(s, options.unit.value_or(std::string()));
  } else if (options.unit) {
    dataset.setSpacing(dataset.spacing(), *options.unit);
  }
  return dataset;
}

Dataset openChannels(const std::vector<std::filesystem::path>& paths, const ReadOptions& options) {
  if (paths.empty())
    throw Error(ErrorCode::InvalidArgument, "no input files given");
  Dataset dataset = openDataset(paths.front(), options);
  for (std::size_t i = 1; i < paths.size(); ++i) {
    dataset.appendChannels(openDataset(paths[i], options));
  }
  if (paths.size() > 1)
    dataset.setReader(dataset.reader() + "+channels");
  return dataset;
}

SlabSeries openSlabSeries(const std::vector<std::filesystem::path>& paths,
                          const ReadOptions& given) {
  if (paths.empty())
    throw Error(ErrorCode::InvalidArgument, "no input files given");
  ReadOptions options = given;
  if (!options.memoryLimit)
    options.memoryLimit = defaultMemoryLimit();
  std::optional<SlabSeries> series;
  const std::filesystem::path& path = paths.front();
  if (paths.size() == 1 && std::filesystem::exists(path)) {
    forgetCheckedClaim();
    series = ReaderRegistry::instance().readerFor(path).openSlabs(path, options);
  }
  if (!series) {
    options.streamFrames = false;
    series = slabsOf(openChannels(paths, options));
  } else if (options.spacing || options.unit) {
    // openChannels applied them to the dataset read whole.
    if (options.spacing) {
      const glm::dvec3& s = *options.spacing;
      if (!(s.x > 0 && s.y > 0 && s.z > 0))
        throw Error(ErrorCode::InvalidArgument, path, "voxel spacing must be positive");
      series->shape.spacing = s;
    }
    if (options.unit)
      series->shape.unit = *options.unit;
  }
  return std::move(*series);
}

std::shared_ptr<const BrickSource> openBrickSource(const std::filesystem::path& path,
                                                   const ReadOptions& options) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    throw Error(ErrorCode::NotFound, path, "no such file or folder");
  return ReaderRegistry::instance().readerFor(path).openBricks(path, options);
}

}  // namespace fluxel

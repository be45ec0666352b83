// NRRD reader (teem's own format): attached (.nrrd) and detached (.nhdr) headers, raw and
// gzip data (ascii and hex data checked for a size that can hold the values; other encodings
// teem reads pass through without the size checks).
//
// The file is opened twice with teem: once for the header only, so that the size it declares
// is checked against the memory budget and against the data file before anything big is
// allocated, and once for the data.

#include "io/Readers.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <teem/nrrd.h>
#include <zlib.h>

#include "core/Error.h"
#include "io/MemoryBudget.h"

namespace fluxel {
namespace {

namespace fs = std::filesystem;

struct Release {
  void operator()(Nrrd* n) const { nrrdNuke(n); }
  void operator()(NrrdIoState* s) const { nrrdIoStateNix(s); }
  void operator()(FILE* f) const { std::fclose(f); }
};
using NrrdPtr = std::unique_ptr<Nrrd, Release>;
using IoStatePtr = std::unique_ptr<NrrdIoState, Release>;
using FilePtr = std::unique_ptr<FILE, Release>;

// teem keeps its error messages (biff) and its verbosity in process-wide globals, so every
// call into it holds one lock. Debian's teem defaults to verbosity 1 and then prints
// "(_nrrdFormatNRRD_read: reading raw data ... done)" on stderr; 0 keeps it quiet.
class TeemLock {
 public:
  TeemLock() : verbosity_(nrrdStateVerboseIO) { nrrdStateVerboseIO = 0; }
  ~TeemLock() { nrrdStateVerboseIO = verbosity_; }

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  std::lock_guard<std::mutex> lock_{mutex()};  // initialized before verbosity_ is saved
  int verbosity_;
};

// biff's text has one line per call level, outermost first: "[nrrd] function: text". Keeps
// the informative part, outermost to innermost, without the names and the bare "trouble".
std::string takeTeemMessage() {
  char* raw = biffGetDone(NRRD);
  std::istringstream lines(raw ? raw : "");
  std::free(raw);
  std::string result, line;
  while (std::getline(lines, line)) {
    std::string_view text = line;
    if (text.starts_with("[nrrd] "))
      text.remove_prefix(7);
    const std::size_t name =
        text.find_first_not_of("_0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ");
    if (name > 0 && name < text.size() && text[name] == ':')
      text.remove_prefix(name + 1);
    text.remove_prefix(std::min(text.size(), text.find_first_not_of(" \t")));
    text = text.substr(0, text.find_last_not_of(" \t\r") + 1);
    if (text.empty() || text == "trouble" || text.starts_with("trouble reading"))
      continue;
    if (!result.empty())
      result += ": ";
    result += text;
  }
  return "teem: " + (result.empty() ? std::string("unknown error") : result);
}

// teem has no error codes, only words; these are the phrases of teem 1.12. It drops errno
// when a data file does not open: a missing one is the usual cause.
ErrorCode classify(const std::string& message, bool readingData) {
  using enum ErrorCode;
  static const std::pair<const char*, ErrorCode> phrases[] = {
      {"fread got only", Truncated}, {"hit EOF", Truncated},      {"fseek", Truncated},
      {"No such file", NotFound},    {"couldn't open", NotFound}, {"couldn't allocate", TooLarge},
      {"too large", TooLarge}};
  static const char* const contradictions[] = {"already set",     "but dimension is",
                                               "space dimension", "requires size",
                                               "can't have",      "problem with nrrd"};
  for (const auto& [phrase, code] : phrases) {
    if (message.find(phrase) != std::string::npos)
      return code;
  }
  if (readingData)
    return Corrupt;  // the header was fine a moment ago: the data is damaged
  for (const char* phrase : contradictions) {
    if (message.find(phrase) != std::string::npos)
      return Inconsistent;
  }
  return Unreadable;
}

// What zlib finds in the gzip stream at `offset` of `file`: how it ends, how many bytes it
// inflates to, and whether more follows (a second member, which zlib's inflate stops at).
struct GzipScan {
  enum { Whole, Cut, Damaged } end = Damaged;
  std::size_t bytes = 0;
  bool more = false;
  std::string message;
};

GzipScan scanGzip(FILE* file, long offset) {
  GzipScan scan;
  z_stream zs{};
  if (std::fseek(file, offset, SEEK_SET) != 0 || inflateInit2(&zs, 16 + MAX_WBITS) != Z_OK)
    return scan;
  std::vector<unsigned char> in(1 << 16), out(1 << 16);
  int ret = Z_OK;
  while (ret == Z_OK) {
    if (zs.avail_in == 0) {
      zs.avail_in = static_cast<uInt>(std::fread(in.data(), 1, in.size(), file));
      zs.next_in = in.data();
      if (zs.avail_in == 0)
        break;
    }
    zs.next_out = out.data();
    zs.avail_out = static_cast<uInt>(out.size());
    ret = inflate(&zs, Z_NO_FLUSH);
  }
  scan.end = ret == Z_STREAM_END                 ? GzipScan::Whole
             : ret == Z_OK || ret == Z_BUF_ERROR ? GzipScan::Cut
                                                 : GzipScan::Damaged;
  scan.bytes = zs.total_out;
  scan.more = ret == Z_STREAM_END && (zs.avail_in > 0 || std::fgetc(file) != EOF);
  scan.message = std::string("zlib: ") + (zs.msg ? zs.msg : "error " + std::to_string(ret));
  inflateEnd(&zs);
  return scan;
}

// What pass one learns: the header, and the data file positioned where the data starts
// (teem applies "line skip" and, for uncompressed data, "byte skip"). No data file when the
// data is split over several files: teem keeps only a single one open.
struct Header {
  NrrdPtr nrrd;
  std::string encoding;
  std::string dataName;  // as the header names it; empty when attached
  FilePtr dataFile;
  long dataOffset = 0;
  long byteSkip = 0;
  int endian = airEndianUnknown;  // of raw data in the file
};

// nrrdLoad does not open "-" as a file but reads standard input.
std::string teemPath(const fs::path& path) {
  return path == "-" ? std::string("./-") : path.string();
}

Header readHeader(const fs::path& path) {
  Header h;
  h.nrrd.reset(nrrdNew());
  IoStatePtr nio(nrrdIoStateNew());
  if (!h.nrrd || !nio)
    throw Error(ErrorCode::TooLarge, path, "out of memory");
  nio->skipData = AIR_TRUE;
  nio->keepNrrdDataFileOpen = AIR_TRUE;
  TeemLock lock;
  const bool loaded = nrrdLoad(h.nrrd.get(), teemPath(path).c_str(), nio.get()) == 0;
  // On success the kept file is ours. On failure nrrdLoad has closed the header file, which
  // is also the data file of an attached header; a detached data file is still ours.
  FILE* kept = nio->dataFile;
  nio->dataFile = nullptr;
  if (kept && (loaded || kept != nio->headerFile))
    h.dataFile.reset(kept);
  if (!loaded) {
    const std::string message = takeTeemMessage();
    throw Error(classify(message, false), path, message);
  }
  h.encoding = nio->encoding ? nio->encoding->name : "";  // teem names ascii "ASCII"
  std::transform(h.encoding.begin(), h.encoding.end(), h.encoding.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (nio->dataFNArr && nio->dataFNArr->len > 0)
    h.dataName = nio->dataFN[0];
  h.byteSkip = nio->byteSkip;
  h.endian = nio->endian;
  if (h.dataFile)
    h.dataOffset = std::ftell(h.dataFile.get());
  return h;
}

// How the teem axes map to channels and x, y, z.
struct Layout {
  VoxelType type = VoxelType::UInt8;
  int channelAxis = -1;  // -1 without channels
  std::size_t channels = 1;
  int timeAxis = -1;  // -1 without time points
  std::size_t frames = 1;
  std::array<unsigned, 3> spatial{0, 1, 2};
  Extent extent;
};

// "space directions: none" is stored as a NaN vector.
bool hasDirection(const Nrrd& n, unsigned axis) {
  return n.spaceDim > 0 && std::isfinite(n.axis[axis].spaceDirection[0]);
}

Layout describe(const fs::path& path, const Nrrd& n) {
  const int t = n.type;
  if (t != nrrdTypeUChar && t != nrrdTypeUShort && t != nrrdTypeFloat) {
    throw Error(ErrorCode::Unsupported, path,
                "voxel type \"" + std::string(airEnumStr(nrrdType, t)) +
                    "\" is not supported (only uchar, ushort and float are)");
  }
  if (n.dim < 3 || n.dim > 5) {
    throw Error(ErrorCode::Unsupported, path,
                std::to_string(n.dim) +
                    "D data is not supported: a volume needs 3 axes, with one more for channels "
                    "and one of kind \"time\" for time points");
  }
  Layout l;
  l.type = t == nrrdTypeUChar    ? VoxelType::UInt8
           : t == nrrdTypeUShort ? VoxelType::UInt16
                                 : VoxelType::Float32;
  // Time points lie along the axis of kind "time".
  for (unsigned a = 0; a < n.dim; ++a) {
    if (n.axis[a].kind != nrrdKindTime)
      continue;
    if (l.timeAxis >= 0)
      throw Error(ErrorCode::Unsupported, path, "two axes are of kind \"time\"");
    l.timeAxis = static_cast<int>(a);
    l.frames = n.axis[a].size;
  }
  const unsigned dims = n.dim - (l.timeAxis >= 0 ? 1u : 0u);  // without time
  // Channels lie along an axis whose kind is known but not a domain kind (vector, RGB-color,
  // list, ...) or whose space direction is "none".
  std::vector<unsigned> channelAxes;
  for (unsigned a = 0; a < n.dim; ++a) {
    const int kind = n.axis[a].kind;
    if (static_cast<int>(a) == l.timeAxis)
      continue;
    if ((kind != nrrdKindUnknown && !nrrdKindIsDomain(kind)) ||
        (n.spaceDim > 0 && !hasDirection(n, a))) {
      channelAxes.push_back(a);
    }
  }
  // Nothing says: a short fastest axis is interleaved channels (RGB and the like).
  if (dims == 4 && channelAxes.empty() && n.axis[0].size <= 16 &&
      n.axis[0].kind == nrrdKindUnknown && !hasDirection(n, 0) && l.timeAxis != 0) {
    channelAxes.push_back(0);
  }
  if (dims < 3 || dims > 4 || channelAxes.size() != dims - 3) {
    throw Error(ErrorCode::Unsupported, path,
                std::to_string(channelAxes.size()) + " of the " + std::to_string(n.dim) +
                    " axes are non-spatial (by kind or space direction \"none\"), but " +
                    (l.timeAxis >= 0 ? "besides the time axis " : "") +
                    (dims == 3 ? "a 3D volume needs none" : "a 4D one needs one, for channels"));
  }
  if (dims == 4)
    l.channelAxis = static_cast<int>(channelAxes[0]);
  if (l.channelAxis >= 0)
    l.channels = n.axis[l.channelAxis].size;
  for (unsigned a = 0, next = 0; a < n.dim; ++a) {
    if (static_cast<int>(a) != l.channelAxis && static_cast<int>(a) != l.timeAxis)
      l.spatial[next++] = a;
  }
  l.extent = {n.axis[l.spatial[0]].size, n.axis[l.spatial[1]].size, n.axis[l.spatial[2]].size};
  return l;
}

// Axis spacing if set, else the length of the space direction, else 1. A negative spacing
// only says the axis runs backwards.
double spacingOf(const Nrrd& n, unsigned axis) {
  const double s = n.axis[axis].spacing;
  if (std::isfinite(s) && s != 0.0)
    return std::abs(s);
  if (hasDirection(n, axis)) {
    const double norm = nrrdSpaceVecNorm(n.spaceDim, n.axis[axis].spaceDirection);
    if (std::isfinite(norm) && norm > 0.0)
      return norm;
  }
  return 1.0;
}

std::string normalizeUnit(std::string unit) {
  for (const char* micro : {"um", "micron", "microns", "\xC2\xB5m", "\xCE\xBCm", "\xB5m"}) {
    if (unit == micro)
      return "\xC2\xB5m";
  }
  return unit;
}

// The units of the spatial axes (teem allows them only without space directions), else the
// space units that the direction vectors are measured in.
std::string unitOf(const Nrrd& n, const Layout& l) {
  for (unsigned a : l.spatial) {
    if (n.axis[a].units && *n.axis[a].units)
      return normalizeUnit(n.axis[a].units);
  }
  for (unsigned d = 0; d < n.spaceDim && d < NRRD_SPACE_DIM_MAX; ++d) {
    if (n.spaceUnits[d] && *n.spaceUnits[d])
      return normalizeUnit(n.spaceUnits[d]);
  }
  return {};
}

std::vector<ChannelInfo> channelInfos(const Nrrd& n, const Layout& l) {
  std::vector<ChannelInfo> infos(l.channels);
  const int kind = l.channelAxis < 0 ? nrrdKindUnknown : n.axis[l.channelAxis].kind;
  const bool rgb = kind == nrrdKindRGBColor || kind == nrrdKindRGBAColor;
  for (std::size_t c = 0; c < l.channels; ++c) {
    static const char* const rgbNames[] = {"Red", "Green", "Blue", "Alpha"};
    infos[c].name = rgb ? rgbNames[c] : "Channel " + std::to_string(c + 1);
  }
  return infos;
}

[[noreturn]] void throwGzipError(const fs::path& path, const GzipScan& scan, std::size_t wanted,
                                 const std::string& teemMessage) {
  const std::string suffix = teemMessage.empty() ? "" : "; " + teemMessage;
  if (scan.end == GzipScan::Damaged)
    throw Error(ErrorCode::Corrupt, path,
                "the gzip data is damaged (" + scan.message + ")" + suffix);
  throw Error(ErrorCode::Truncated, path,
              std::string(scan.end == GzipScan::Cut ? "the gzip data breaks off after "
                                                    : "the gzip data holds only ") +
                  std::to_string(scan.bytes) + " of the " + std::to_string(wanted) +
                  " bytes the header declares" + suffix);
}

// Checks the data file before the data is allocated. Raw data is read with fread, so a short
// file shows in its size. teem's gzip reader takes data without the gzip signature (1f 8b) as
// uncompressed bytes and returns garbage without an error, and leaks its zlib state when it
// fails; the trailer's uncompressed size (ISIZE) tells whether the stream is whole, and only
// when it disagrees is the stream inflated here. With several data files teem keeps none
// open; it then says "fread got only ..." itself.
void checkDataFile(const fs::path& path, const Header& h, std::size_t needed,
                   std::size_t valueBytes) {
  FILE* f = h.dataFile.get();
  if (!f || std::fseek(f, 0, SEEK_END) != 0)
    return;
  const long end = std::ftell(f);
  const std::size_t have = end > h.dataOffset ? static_cast<std::size_t>(end - h.dataOffset) : 0;
  const std::string holds =
      (h.dataName.empty() ? "the file holds " : "data file \"" + h.dataName + "\" holds ") +
      std::to_string(have) + " bytes of data";
  if (h.encoding == "raw" && have < needed) {
    throw Error(ErrorCode::Truncated, path,
                holds + " but the header declares " + std::to_string(needed));
  }
  // Text takes at least a character and a separator a value, hex two
  // characters a byte: a file too short for that is refused before the
  // data is allocated.
  const std::size_t values = needed / std::max<std::size_t>(valueBytes, 1);
  if (h.encoding == "ascii" && values > 0 && have < 2 * values - 1) {
    throw Error(ErrorCode::Truncated, path,
                holds + ", too few for the " + std::to_string(values) +
                    " values the header declares as text");
  }
  if (h.encoding == "hex" && have < 2 * needed) {
    throw Error(ErrorCode::Truncated, path,
                holds + ", too few for the " + std::to_string(needed) +
                    " bytes the header declares in hex");
  }
  if (h.encoding != "gzip")
    return;
  std::array<unsigned char, 4> head{}, tail{};
  std::fseek(f, h.dataOffset, SEEK_SET);
  const bool signature =
      std::fread(head.data(), 1, 2, f) == 2 && head[0] == 0x1f && head[1] == 0x8b;
  if (!signature) {
    throw Error(have < 2 ? ErrorCode::Truncated : ErrorCode::Corrupt, path,
                holds + ", which do not start a gzip stream");
  }
  const std::size_t wanted = needed + static_cast<std::size_t>(std::max(h.byteSkip, 0L));
  std::fseek(f, end - 4, SEEK_SET);
  if (have >= 18 && std::fread(tail.data(), 1, 4, f) == 4 &&
      (tail[0] | tail[1] << 8 | tail[2] << 16 | static_cast<std::uint32_t>(tail[3]) << 24) ==
          static_cast<std::uint32_t>(wanted)) {
    return;
  }
  const GzipScan scan = scanGzip(f, h.dataOffset);
  // Data that is all there reads, even when the trailer is cut off (teem ignores the trailer).
  if (scan.end == GzipScan::Damaged || (scan.bytes < wanted && !scan.more))
    throwGzipError(path, scan, wanted, "");
}

// The bytes of raw data the data file holds after the data offset; nullopt for other
// encodings and for data split over several files.
std::optional<std::size_t> rawBytesPresent(const Header& h) {
  FILE* f = h.dataFile.get();
  if (h.encoding != "raw" || !f || std::fseek(f, 0, SEEK_END) != 0)
    return std::nullopt;
  const long end = std::ftell(f);
  return end > h.dataOffset ? static_cast<std::size_t>(end - h.dataOffset) : 0;
}

NrrdPtr readData(const fs::path& path, const Header& h, std::size_t needed) {
  NrrdPtr n(nrrdNew());
  IoStatePtr nio(nrrdIoStateNew());
  if (!n || !nio)
    throw Error(ErrorCode::TooLarge, path, "out of memory");
  std::string message;
  {
    TeemLock lock;
    if (nrrdLoad(n.get(), teemPath(path).c_str(), nio.get()) == 0)
      return n;
    message = takeTeemMessage();
  }
  const ErrorCode code = classify(message, true);
  // teem says "expected N bytes but received M" for a cut and for a damaged gzip stream alike.
  if (h.encoding == "gzip" && code == ErrorCode::Corrupt && h.dataFile)
    throwGzipError(path, scanGzip(h.dataFile.get(), h.dataOffset), needed, message);
  throw Error(code, path, message);
}

// Copies channel c at time point f out of `data`, laid out as teem's array (axis 0
// fastest), into a new x-fastest volume.
template <typename T>
Volume extractChannel(const Nrrd& n, const Layout& l, std::size_t c, std::size_t f,
                      const void* data) {
  std::array<std::size_t, 5> stride{1, 1, 1, 1, 1};
  for (unsigned a = 1; a < n.dim; ++a)
    stride[a] = stride[a - 1] * n.axis[a - 1].size;
  const std::size_t sx = stride[l.spatial[0]], sy = stride[l.spatial[1]];
  const std::size_t sz = stride[l.spatial[2]];
  const std::size_t sc = l.channelAxis >= 0 ? stride[static_cast<unsigned>(l.channelAxis)] : 0;
  const std::size_t sf = l.timeAxis >= 0 ? stride[static_cast<unsigned>(l.timeAxis)] : 0;
  Volume v = Volume::allocate(l.type, l.extent);
  T* dst = v.voxels<T>().data();
  const T* src = static_cast<const T*>(data) + c * sc + f * sf;
  for (std::size_t z = 0; z < l.extent.z; ++z) {
    for (std::size_t y = 0; y < l.extent.y; ++y) {
      const T* row = src + z * sz + y * sy;
      for (std::size_t x = 0; x < l.extent.x; ++x)
        *dst++ = row[x * sx];
    }
  }
  return v;
}

// Reverses the bytes of each `size`-byte value.
void swapBytes(std::span<std::byte> bytes, std::size_t size) {
  if (size < 2)
    return;
  for (std::size_t i = 0; i + size <= bytes.size(); i += size)
    std::reverse(bytes.begin() + static_cast<std::ptrdiff_t>(i),
                 bytes.begin() + static_cast<std::ptrdiff_t>(i + size));
}

// The time points of a raw NRRD whose time axis is the slowest: each one run of
// bytes in the data file, read with one seek.
class NrrdFrames final : public FrameSource {
 public:
  NrrdFrames(fs::path path, Header header, const Layout& layout)
      : path_(std::move(path)), header_(std::move(header)), layout_(layout) {
    frameBytes_ = layout.extent.voxelCount() * layout.channels * bytesPerVoxel(layout.type);
  }
  std::vector<Volume> readFrame(std::size_t frame) const override {
    FILE* f = header_.dataFile.get();
    const long offset = header_.dataOffset + static_cast<long>(frame * frameBytes_);
    Volume raw = Volume::allocate(layout_.type, {frameBytes_ / bytesPerVoxel(layout_.type), 1, 1});
    if (std::fseek(f, offset, SEEK_SET) != 0 ||
        std::fread(raw.bytes().data(), 1, frameBytes_, f) != frameBytes_) {
      throw Error(ErrorCode::Truncated, path_,
                  "the data of time point " + std::to_string(frame + 1) + " of " +
                      std::to_string(layout_.frames) + " end early (the file changed?)");
    }
    const bool swap = header_.endian != airEndianUnknown && header_.endian != airMyEndian();
    if (swap)
      swapBytes(raw.bytes(), bytesPerVoxel(layout_.type));
    std::vector<Volume> volumes;
    const bool plain = layout_.channels == 1 && layout_.spatial == std::array<unsigned, 3>{0, 1, 2};
    for (std::size_t c = 0; c < layout_.channels; ++c) {
      if (plain) {
        Volume v = Volume::allocate(layout_.type, layout_.extent);
        std::memcpy(v.bytes().data(), raw.bytes().data(), frameBytes_);
        volumes.push_back(std::move(v));
        continue;
      }
      volumes.push_back(visitVoxelType(layout_.type, [&](auto tag) {
        return extractChannel<decltype(tag)>(*header_.nrrd, layout_, c, 0, raw.bytes().data());
      }));
    }
    return volumes;
  }

 private:
  fs::path path_;
  Header header_;
  Layout layout_;
  std::size_t frameBytes_ = 0;
};

// "time point 1" or "time points 1–3".
std::string countedRange(const char* one, const char* many, std::size_t last) {
  return last == 1 ? std::string(one) + " 1" : std::string(many) + " 1–" + std::to_string(last);
}

// What is readable of raw data that end early (ReadOptions::salvage): the leading complete
// time points when time is the slowest axis, else (or with less than one) the leading
// complete z planes of the first, when z is the slowest axis after time. Nullopt when the
// data are whole or not raw in one file (then the usual checks refuse them).
std::optional<Dataset> salvageRaw(const fs::path& path, const Header& h, const Layout& layout,
                                  std::size_t needed) {
  const std::optional<std::size_t> have = rawBytesPresent(h);
  if (!have || *have >= needed)
    return std::nullopt;
  const Nrrd& n = *h.nrrd;
  const std::string why = "the file holds " + std::to_string(*have) +
                          " bytes of data but the header declares " + std::to_string(needed);
  const std::size_t frameBytes = needed / layout.frames;
  int slowest = static_cast<int>(n.dim) - 1;
  Layout kept = layout;
  std::string what;
  if (slowest == layout.timeAxis && *have >= frameBytes) {
    kept.frames = *have / frameBytes;
    what = countedRange("time point", "time points", kept.frames) + " of " +
           std::to_string(layout.frames);
  } else {
    if (slowest == layout.timeAxis)
      --slowest;
    const bool timeFaster = layout.timeAxis >= 0 && layout.timeAxis != static_cast<int>(n.dim) - 1;
    if (slowest != static_cast<int>(layout.spatial[2]) || (timeFaster && layout.frames > 1)) {
      throw Error(ErrorCode::Truncated, path,
                  why +
                      "; its z axis is not the slowest, so no complete plane comes first and "
                      "nothing can be salvaged");
    }
    kept.frames = 1;
    kept.extent.z = *have / (frameBytes / layout.extent.z);
    if (kept.extent.z == 0) {
      throw Error(ErrorCode::Truncated, path,
                  why +
                      "; not one z plane of every channel is readable, so nothing can be "
                      "salvaged");
    }
    what = countedRange("z plane", "z planes", kept.extent.z) + " of " +
           std::to_string(layout.extent.z);
    if (layout.frames > 1)
      what += " of time point 1 of " + std::to_string(layout.frames);
  }
  const std::size_t voxel = bytesPerVoxel(layout.type);
  const std::size_t keepBytes = kept.frames * (kept.extent.z == layout.extent.z
                                                   ? frameBytes
                                                   : frameBytes / layout.extent.z * kept.extent.z);
  Volume raw = Volume::allocate(layout.type, {keepBytes / voxel, 1, 1});
  FILE* file = h.dataFile.get();
  if (std::fseek(file, h.dataOffset, SEEK_SET) != 0 ||
      std::fread(raw.bytes().data(), 1, keepBytes, file) != keepBytes)
    throw Error(ErrorCode::Truncated, path, why + " (and the file changed while being read)");
  if (h.endian != airEndianUnknown && h.endian != airMyEndian())
    swapBytes(raw.bytes(), voxel);

  const glm::dvec3 spacing{spacingOf(n, layout.spatial[0]), spacingOf(n, layout.spatial[1]),
                           spacingOf(n, layout.spatial[2])};
  const std::string unit = unitOf(n, layout);
  Dataset dataset(channelInfos(n, layout), kept.frames);
  for (std::size_t f = 0; f < kept.frames; ++f) {
    for (std::size_t c = 0; c < kept.channels; ++c) {
      Volume v = visitVoxelType(layout.type, [&](auto tag) {
        return extractChannel<decltype(tag)>(n, kept, c, f, raw.bytes().data());
      });
      v.setSpacing(spacing);
      v.setUnit(unit);
      dataset.setVolume(c, f, std::move(v));
    }
  }
  const std::size_t planes = kept.channels * kept.extent.z * kept.frames;
  const std::size_t declared = layout.channels * layout.extent.z * layout.frames;
  dataset.addNote("salvaged: " + std::to_string(planes) + " of " + std::to_string(declared) +
                  " planes (" + what + "); " + why);
  dataset.setSource(path.string());
  dataset.setReader("nrrd");
  return dataset;
}

class NrrdReader final : public Reader {
 public:
  std::string_view name() const override { return "nrrd"; }
  bool canSalvage() const override { return true; }

  bool probe(const ProbeInput& input) const override {
    static constexpr std::string_view magic = "NRRD000";
    return !input.isDirectory && input.head.size() >= magic.size() &&
           std::memcmp(input.head.data(), magic.data(), magic.size()) == 0;
  }

  std::optional<Dataset> openStreamed(const fs::path& path, const ReadOptions& options,
                                      std::size_t budget) const override {
    Header header = readHeader(path);
    const Layout layout = describe(path, *header.nrrd);
    const Nrrd& n = *header.nrrd;
    ReadOptions unlimited;  // the series need not fit, only what is kept of it
    unlimited.memoryLimit = SIZE_MAX;
    if (layout.frames <= 1 || header.encoding != "raw" || !header.dataFile ||
        layout.timeAxis != static_cast<int>(n.dim) - 1)
      return std::nullopt;
    const std::size_t bytes =
        checkedByteCount(path,
                         {layout.extent.x, layout.extent.y, layout.extent.z, layout.channels,
                          layout.frames, bytesPerVoxel(layout.type)},
                         unlimited);
    // Two time points are kept, and one more is read.
    checkedByteCount(path,
                     {layout.extent.x, layout.extent.y, layout.extent.z, layout.channels, 3,
                      bytesPerVoxel(layout.type)},
                     options);
    if (options.salvage && rawBytesPresent(header).value_or(bytes) < bytes)
      return std::nullopt;  // read() reads what is there
    checkDataFile(path, header, bytes, bytesPerVoxel(layout.type));
    FrameShape shape{layout.type,
                     layout.extent,
                     {spacingOf(n, layout.spatial[0]), spacingOf(n, layout.spatial[1]),
                      spacingOf(n, layout.spatial[2])},
                     unitOf(n, layout),
                     layout.channels};
    std::vector<ChannelInfo> infos = channelInfos(n, layout);
    auto source = std::make_shared<NrrdFrames>(path, std::move(header), layout);
    Dataset dataset = Dataset::streamed(std::move(infos), layout.frames, shape, source, budget);
    dataset.setSource(path.string());
    dataset.setReader("nrrd");
    return dataset;
  }

  Dataset read(const fs::path& path, const ReadOptions& options) const override {
    Header header = readHeader(path);
    const Layout layout = describe(path, *header.nrrd);
    const std::size_t bytes =
        checkedByteCount(path,
                         {layout.extent.x, layout.extent.y, layout.extent.z, layout.channels,
                          layout.frames, bytesPerVoxel(layout.type)},
                         options);
    // Splitting channels or time points copies them out of teem's buffer: the peak is
    // twice the data.
    if (layout.channels > 1 || layout.frames > 1)
      checkedByteCount(path, {bytes, 2}, options);
    if (options.salvage) {
      if (std::optional<Dataset> salvaged = salvageRaw(path, header, layout, bytes))
        return std::move(*salvaged);
    }
    checkDataFile(path, header, bytes, bytesPerVoxel(layout.type));

    NrrdPtr n = readData(path, header, bytes);
    bool same = n->dim == header.nrrd->dim && n->type == header.nrrd->type && n->data;
    for (unsigned a = 0; same && a < n->dim; ++a) {
      same = n->axis[a].size == header.nrrd->axis[a].size;
    }
    if (!same)
      throw Error(ErrorCode::Inconsistent, path, "the file changed while being read");

    const glm::dvec3 spacing{spacingOf(*n, layout.spatial[0]), spacingOf(*n, layout.spatial[1]),
                             spacingOf(*n, layout.spatial[2])};
    const std::string unit = unitOf(*n, layout);
    Dataset dataset(channelInfos(*n, layout), layout.frames);
    for (std::size_t i = 0; i < layout.channels * layout.frames; ++i) {
      const std::size_t c = i % layout.channels, f = i / layout.channels;
      Volume v;
      if (layout.channels == 1 && layout.frames == 1) {
        // One channel is already x-fastest: take teem's malloc'd buffer instead of copying.
        auto* data = static_cast<std::byte*>(n->data);
        n->data = nullptr;  // nrrdNuke then frees the rest of the struct only
        v = Volume::adopt(layout.type, layout.extent, data, [](std::byte* p) { std::free(p); });
      } else {
        v = visitVoxelType(layout.type, [&](auto tag) {
          return extractChannel<decltype(tag)>(*n, layout, c, f, n->data);
        });
      }
      v.setSpacing(spacing);
      v.setUnit(unit);
      dataset.setVolume(c, f, std::move(v));
    }
    dataset.setSource(path.string());
    dataset.setReader("nrrd");
    return dataset;
  }
};

}  // namespace

std::unique_ptr<Reader> makeNrrdReader() {
  return std::make_unique<NrrdReader>();
}

}  // namespace fluxel

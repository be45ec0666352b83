// The NRRD reader against files written by teem's own command-line tool (teem-unu): the voxel
// data is written here, wrapped into NRRD by teem-unu, and must come back exactly.

#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <span>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "core/Dataset.h"
#include "core/Error.h"
#include "io/ReaderRegistry.h"
#include "io/Readers.h"
#include "support/Sanitizers.h"
#include "support/TestSupport.h"

#ifdef FLUXEL_ASAN
#include <sanitizer/lsan_interface.h>
#endif

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

namespace fs = std::filesystem;
using test::runCommand;
using test::scratchDir;
using test::shellQuote;

bool haveUnu() {
  return runCommand("command -v teem-unu") == 0;
}

// ./dev installs teem-apps; without it these tests fail rather than pass
// vacuously.
#define REQUIRE_UNU() ASSERT_TRUE(haveUnu()) << "teem-unu (Debian teem-apps) is not installed"

// Runs a shell command line in `dir` (teem-unu writes header-relative data file names).
void unu(const fs::path& dir, const std::string& commandLine) {
  std::string output;
  const int rc =
      runCommand("cd " + shellQuote(dir.string()) + " && { " + commandLine + "; }", &output);
  ASSERT_EQ(rc, 0) << commandLine << "\n" << output;
}

// The value of channel c at (x, y, z): differs per voxel and channel, and for uint16 uses
// both bytes, so byte order mistakes show.
template <typename T>
T valueAt(std::size_t c, std::size_t x, std::size_t y, std::size_t z) {
  const std::size_t base = x + 10 * y + 100 * z + 1000 * c;
  if constexpr (std::is_same_v<T, std::uint8_t>) {
    return static_cast<T>((base + 3 * c) % 251);
  } else if constexpr (std::is_same_v<T, std::uint16_t>) {
    return static_cast<T>(base + 257);
  } else {
    return static_cast<T>(static_cast<double>(base) * 0.25 - 3.5);
  }
}

// The array as teem sees it: sizes fastest axis first; channelAxis -1 for 3D.
struct Shape {
  std::vector<std::size_t> sizes;
  int channelAxis = -1;

  std::string sizeArgs() const {
    std::string s;
    for (std::size_t n : sizes)
      s += " " + std::to_string(n);
    return s;
  }
  std::size_t channels() const { return channelAxis < 0 ? 1 : sizes[channelAxis]; }
  Extent extent() const {
    std::vector<std::size_t> spatial;
    for (std::size_t a = 0; a < sizes.size(); ++a) {
      if (static_cast<int>(a) != channelAxis)
        spatial.push_back(sizes[a]);
    }
    return {spatial[0], spatial[1], spatial[2]};
  }
};

// Writes the voxels in teem's order (axis 0 fastest) to dir/name.
template <typename T>
void writeRaw(const fs::path& file, const Shape& shape) {
  std::size_t count = 1;
  for (std::size_t n : shape.sizes)
    count *= n;
  std::vector<T> data(count);
  for (std::size_t i = 0; i < count; ++i) {
    std::size_t rest = i, c = 0, spatial[3] = {0, 0, 0}, next = 0;
    for (std::size_t a = 0; a < shape.sizes.size(); ++a) {
      const std::size_t coord = rest % shape.sizes[a];
      rest /= shape.sizes[a];
      if (static_cast<int>(a) == shape.channelAxis) {
        c = coord;
      } else {
        spatial[next++] = coord;
      }
    }
    data[i] = valueAt<T>(c, spatial[0], spatial[1], spatial[2]);
  }
  std::ofstream out(file, std::ios::binary);
  out.write(reinterpret_cast<const char*>(data.data()),
            static_cast<std::streamsize>(data.size() * sizeof(T)));
}

template <typename T>
void expectVoxels(const Dataset& d, const Shape& shape) {
  ASSERT_EQ(d.type(), voxelTypeOf<T>());
  ASSERT_EQ(d.channelCount(), shape.channels());
  ASSERT_EQ(d.frameCount(), 1u);
  const Extent e = shape.extent();
  ASSERT_EQ(d.extent(), e);
  std::size_t wrong = 0;
  for (std::size_t c = 0; c < shape.channels(); ++c) {
    const Volume& v = d.volume(c);
    ASSERT_EQ(v.extent(), e);
    const auto voxels = v.voxels<T>();
    for (std::size_t z = 0; z < e.z; ++z) {
      for (std::size_t y = 0; y < e.y; ++y) {
        for (std::size_t x = 0; x < e.x; ++x) {
          const T want = valueAt<T>(c, x, y, z);
          if (voxels[v.index(x, y, z)] != want && wrong++ == 0) {
            ADD_FAILURE() << "channel " << c << " (" << x << "," << y << "," << z
                          << "): " << +voxels[v.index(x, y, z)] << " != " << +want;
          }
        }
      }
    }
  }
  EXPECT_EQ(wrong, 0u);
}

void expectSpacing(const Dataset& d, const glm::dvec3& spacing, const std::string& unit) {
  for (std::size_t c = 0; c < d.channelCount(); ++c) {
    EXPECT_NEAR(d.volume(c).spacing().x, spacing.x, 1e-12);
    EXPECT_NEAR(d.volume(c).spacing().y, spacing.y, 1e-12);
    EXPECT_NEAR(d.volume(c).spacing().z, spacing.z, 1e-12);
    EXPECT_EQ(d.volume(c).unit(), unit);
  }
}

Dataset read(const fs::path& file, const ReadOptions& options = {}) {
  return makeNrrdReader()->read(file, options);
}

void expectError(const fs::path& file, ErrorCode code, const ReadOptions& options = {}) {
  try {
    read(file, options);
    ADD_FAILURE() << "no error for " << file;
  } catch (const Error& e) {
    EXPECT_EQ(toString(e.code()), toString(code)) << e.what();
    EXPECT_NE(std::string(e.what()).find(file.filename().string()), std::string::npos) << e.what();
  }
}

// teem 1.12 leaks on two of its error paths, which no caller can prevent: _nrrdRead keeps its
// airMop when the final _nrrdCheck fails, and the gzip reader keeps its zlib stream when the
// data is damaged. Leak checking is off only around those reads.
void expectErrorTeemLeaks(const fs::path& file, ErrorCode code) {
#ifdef FLUXEL_ASAN
  __lsan::ScopedDisabler teemLeaks;
#endif
  expectError(file, code);
}

void writeText(const fs::path& file, const std::string& text) {
  std::ofstream(file, std::ios::binary) << text;
}

void truncateBy(const fs::path& file, std::uintmax_t bytes) {
  fs::resize_file(file, fs::file_size(file) - bytes);
}

// ---- reading --------------------------------------------------------------------------

TEST(NrrdReader, ProbesTheMagicOnly) {
  auto reader = makeNrrdReader();
  EXPECT_EQ(reader->name(), "nrrd");
  const std::string nrrd = "NRRD0004\ntype: uchar\n", tiff = "II*\0", shortHead = "NRRD0";
  auto probe = [&](const std::string& head, bool dir = false) {
    return reader->probe({"x.nrrd", dir, std::as_bytes(std::span(head.data(), head.size()))});
  };
  EXPECT_TRUE(probe(nrrd));
  EXPECT_TRUE(probe("NRRD0001\n"));
  EXPECT_FALSE(probe(tiff));
  EXPECT_FALSE(probe(shortHead));
  EXPECT_FALSE(probe(nrrd, true));
}

TEST(NrrdReader, ReadsUInt16RawAttachedWithSpacingAndUnits) {
  REQUIRE_UNU();
  const fs::path dir = scratchDir("nrrd/u16_raw");
  const Shape shape{{7, 5, 3}};
  writeRaw<std::uint16_t>(dir / "data.raw", shape);
  // unu make 1.12 only writes -u when -l is given as well.
  unu(dir, "teem-unu make -i data.raw -t ushort -s" + shape.sizeArgs() +
               " -sp 0.5 0.25 2 -l x y z -u micron micron micron -o out.nrrd");
  const Dataset d = read(dir / "out.nrrd");
  expectVoxels<std::uint16_t>(d, shape);
  expectSpacing(d, {0.5, 0.25, 2.0}, "µm");
  EXPECT_EQ(d.channels()[0].name, "Channel 1");
  EXPECT_FALSE(d.channels()[0].color.has_value());
  EXPECT_EQ(d.reader(), "nrrd");
}

TEST(NrrdReader, ReadsUInt8GzipAttachedWithoutSpacing) {
  REQUIRE_UNU();
  const fs::path dir = scratchDir("nrrd/u8_gzip");
  const Shape shape{{9, 4, 6}};
  writeRaw<std::uint8_t>(dir / "data.raw", shape);
  // unu make's -e names the encoding of its input; unu save writes gzip.
  unu(dir, "teem-unu make -i data.raw -t uchar -s" + shape.sizeArgs() +
               " | teem-unu save -f nrrd -e gzip -o out.nrrd");
  const Dataset d = read(dir / "out.nrrd");
  expectVoxels<std::uint8_t>(d, shape);
  expectSpacing(d, {1, 1, 1}, "");
}

TEST(NrrdReader, ReadsFloat32RawDetachedHeader) {
  REQUIRE_UNU();
  const fs::path dir = scratchDir("nrrd/f32_nhdr");
  const Shape shape{{6, 5, 4}};
  writeRaw<float>(dir / "data.raw", shape);
  unu(dir, "teem-unu make -h -i data.raw -t float -s" + shape.sizeArgs() +
               " -sp 0.1 0.1 0.3 -l x y z -u um um um -o out.nhdr");
  const Dataset d = read(dir / "out.nhdr");
  expectVoxels<float>(d, shape);
  expectSpacing(d, {0.1, 0.1, 0.3}, "µm");
}

TEST(NrrdReader, ReadsUInt16GzipDetachedBigEndian) {
  REQUIRE_UNU();
  const fs::path dir = scratchDir("nrrd/u16_gzip_nhdr");
  const Shape shape{{5, 6, 7}};
  writeRaw<std::uint16_t>(dir / "data.raw", shape);
  unu(dir, "teem-unu make -i data.raw -t ushort -s" + shape.sizeArgs() +
               " | teem-unu save -f nrrd -e gzip -en big -o out.nhdr");
  ASSERT_TRUE(fs::exists(dir / "out.raw.gz"));
  expectVoxels<std::uint16_t>(read(dir / "out.nhdr"), shape);
}

TEST(NrrdReader, ReadsAsciiEncodingThroughTeem) {
  REQUIRE_UNU();
  const fs::path dir = scratchDir("nrrd/ascii");
  const Shape shape{{4, 3, 2}};
  writeRaw<std::uint16_t>(dir / "data.raw", shape);
  unu(dir, "teem-unu make -i data.raw -t ushort -s" + shape.sizeArgs() +
               " | teem-unu save -f nrrd -e ascii -o out.nrrd");
  expectVoxels<std::uint16_t>(read(dir / "out.nrrd"), shape);
}

// Text data far shorter than its values can be (a character and a
// separator each) is refused before the volume is allocated: 40 million
// values declared in a few bytes.
TEST(NrrdReader, RefusesTextDataTooShortForItsValues) {
  const fs::path dir = scratchDir("nrrd/ascii_short");
  writeText(dir / "short.nrrd",
            "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 3333333 4 3\nencoding: ascii\n\n211 8\n");
  expectError(dir / "short.nrrd", ErrorCode::Truncated);
  writeText(dir / "hex.nrrd",
            "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 3333333 4 3\nencoding: hex\n\nd308\n");
  expectError(dir / "hex.nrrd", ErrorCode::Truncated);
}

TEST(NrrdReader, SplitsInterleavedChannelsOfAnRgbAxisFirst) {
  REQUIRE_UNU();
  const fs::path dir = scratchDir("nrrd/rgb_first");
  const Shape shape{{3, 8, 5, 4}, 0};
  writeRaw<std::uint8_t>(dir / "data.raw", shape);
  unu(dir, "teem-unu make -i data.raw -t uchar -s" + shape.sizeArgs() +
               " -k RGB-color space space space -sp nan 0.5 0.5 1.5 -o out.nrrd");
  const Dataset d = read(dir / "out.nrrd");
  expectVoxels<std::uint8_t>(d, shape);
  expectSpacing(d, {0.5, 0.5, 1.5}, "");
  ASSERT_EQ(d.channelCount(), 3u);
  EXPECT_EQ(d.channels()[0].name, "Red");
  EXPECT_EQ(d.channels()[2].name, "Blue");
}

TEST(NrrdReader, SplitsPlanarChannelsOfAListAxisLast) {
  REQUIRE_UNU();
  const fs::path dir = scratchDir("nrrd/list_last");
  const Shape shape{{6, 5, 4, 5}, 3};
  writeRaw<float>(dir / "data.raw", shape);
  unu(dir, "teem-unu make -i data.raw -t float -s" + shape.sizeArgs() +
               " -k space space space list -sp 0.2 0.3 0.4 nan | teem-unu save -f nrrd -e gzip "
               "-o out.nrrd");
  const Dataset d = read(dir / "out.nrrd");
  expectVoxels<float>(d, shape);
  expectSpacing(d, {0.2, 0.3, 0.4}, "");
  EXPECT_EQ(d.channels()[4].name, "Channel 5");
}

TEST(NrrdReader, FindsTheChannelAxisFromSpaceDirectionNoneAndSpacingFromDirections) {
  REQUIRE_UNU();
  const fs::path dir = scratchDir("nrrd/dirs");
  const Shape shape{{7, 5, 2, 3}, 2};
  writeRaw<std::uint16_t>(dir / "data.raw", shape);
  unu(dir, "teem-unu make -h -i data.raw -t ushort -s" + shape.sizeArgs() +
               " -spc 3 -dirs '(0.2,0,0) (0,0.3,0.4) none (0,0,1.5)' -spu um um um -o out.nhdr");
  const Dataset d = read(dir / "out.nhdr");
  expectVoxels<std::uint16_t>(d, shape);
  expectSpacing(d, {0.2, 0.5, 1.5}, "µm");
}

TEST(NrrdReader, TakesAShortFirstAxisAsChannelsWhenNothingSays) {
  REQUIRE_UNU();
  const fs::path dir = scratchDir("nrrd/no_kinds");
  const Shape shape{{2, 7, 5, 3}, 0};
  writeRaw<std::uint16_t>(dir / "data.raw", shape);
  unu(dir, "teem-unu make -i data.raw -t ushort -s" + shape.sizeArgs() + " -o out.nrrd");
  expectVoxels<std::uint16_t>(read(dir / "out.nrrd"), shape);
}

TEST(NrrdReader, ReadsASingleChannelAxisWithoutCopying) {
  REQUIRE_UNU();
  const fs::path dir = scratchDir("nrrd/one_channel");
  const Shape shape{{6, 5, 4, 1}, 3};
  writeRaw<float>(dir / "data.raw", shape);
  unu(dir, "teem-unu make -i data.raw -t float -s" + shape.sizeArgs() +
               " -k space space space list -o out.nrrd");
  expectVoxels<float>(read(dir / "out.nrrd"), shape);
}

TEST(NrrdReader, OpensThroughTheRegistry) {
  REQUIRE_UNU();
  const fs::path dir = scratchDir("nrrd/registry");
  const Shape shape{{3, 4, 5, 2}, 3};
  writeRaw<std::uint8_t>(dir / "data.raw", shape);
  unu(dir, "teem-unu make -h -i data.raw -t uchar -s" + shape.sizeArgs() +
               " -k domain domain domain vector -o out.nhdr");
  const Dataset d = openDataset(dir / "out.nhdr");
  EXPECT_EQ(d.reader(), "nrrd");
  expectVoxels<std::uint8_t>(d, shape);
}

TEST(NrrdReader, WritesNothingToStandardError) {
  REQUIRE_UNU();
  const fs::path dir = scratchDir("nrrd/quiet");
  const Shape shape{{4, 4, 4}};
  writeRaw<std::uint8_t>(dir / "data.raw", shape);
  unu(dir, "teem-unu make -i data.raw -t uchar -s" + shape.sizeArgs() + " -o out.nrrd");
  writeText(dir / "bad.nrrd", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2\n");
  testing::internal::CaptureStderr();
  read(dir / "out.nrrd");
  EXPECT_THROW(read(dir / "bad.nrrd"), Error);
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
}

// ---- bad input --------------------------------------------------------------------------

TEST(NrrdReader, RefusesHugeSizesBeforeAllocating) {
  const fs::path dir = scratchDir("nrrd/huge");
  writeText(dir / "huge.nrrd",
            "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 100000 100000 100000\n"
            "endian: little\nencoding: raw\n\nabcd");
  expectError(dir / "huge.nrrd", ErrorCode::TooLarge);
  try {
    read(dir / "huge.nrrd");
  } catch (const Error& e) {
    // From checkedByteCount, not from a failed allocation inside teem.
    EXPECT_NE(std::string(e.what()).find("exceeds the memory"), std::string::npos) << e.what();
  }
  // teem itself refuses a count that overflows size_t.
  writeText(dir / "overflow.nrrd",
            "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 100000000000 100000000000 "
            "100000000000\nencoding: raw\n\nabcd");
  expectError(dir / "overflow.nrrd", ErrorCode::TooLarge);
  ReadOptions small;
  small.memoryLimit = 100;
  writeText(dir / "small.nrrd",
            "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 10 10 10\nencoding: raw\n\n" +
                std::string(1000, 'x'));
  expectError(dir / "small.nrrd", ErrorCode::TooLarge, small);
  // Splitting channels needs the data twice.
  small.memoryLimit = 1500;
  writeText(dir / "channels.nrrd",
            "NRRD0004\ntype: uchar\ndimension: 4\nsizes: 2 10 10 5\nencoding: raw\n\n" +
                std::string(1000, 'x'));
  expectError(dir / "channels.nrrd", ErrorCode::TooLarge, small);
  small.memoryLimit = 2000;
  EXPECT_EQ(read(dir / "channels.nrrd", small).channelCount(), 2u);
}

TEST(NrrdReader, ReportsTruncatedRawData) {
  REQUIRE_UNU();
  const fs::path dir = scratchDir("nrrd/truncated_raw");
  const Shape shape{{7, 5, 3}};
  writeRaw<std::uint16_t>(dir / "data.raw", shape);
  unu(dir, "teem-unu make -i data.raw -t ushort -s" + shape.sizeArgs() + " -o out.nrrd");
  unu(dir, "teem-unu make -h -i data.raw -t ushort -s" + shape.sizeArgs() + " -o out.nhdr");
  truncateBy(dir / "out.nrrd", 1);
  expectError(dir / "out.nrrd", ErrorCode::Truncated);
  truncateBy(dir / "data.raw", 20);
  expectError(dir / "out.nhdr", ErrorCode::Truncated);
  fs::remove(dir / "data.raw");
  expectError(dir / "out.nhdr", ErrorCode::NotFound);
}

TEST(NrrdReader, ReportsTruncatedAndGarbledGzipData) {
  REQUIRE_UNU();
  const fs::path dir = scratchDir("nrrd/bad_gzip");
  const Shape shape{{16, 16, 8}};
  writeRaw<std::uint16_t>(dir / "data.raw", shape);
  unu(dir, "teem-unu make -i data.raw -t ushort -s" + shape.sizeArgs() +
               " | teem-unu save -f nrrd -e gzip -o good.nrrd");
  std::string bytes;
  {
    std::ifstream in(dir / "good.nrrd", std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  const std::size_t data = bytes.find("\n\n") + 2;
  ASSERT_GT(bytes.size(), data + 40);

  writeText(dir / "cut.nrrd", bytes.substr(0, data + (bytes.size() - data) / 2));
  expectError(dir / "cut.nrrd", ErrorCode::Truncated);
  writeText(dir / "empty.nrrd", bytes.substr(0, data));
  expectError(dir / "empty.nrrd", ErrorCode::Truncated);
  // Without the trailer (checksum and size) the data is all there still.
  writeText(dir / "trailer.nrrd", bytes.substr(0, bytes.size() - 3));
  expectVoxels<std::uint16_t>(read(dir / "trailer.nrrd"), shape);
  // A whole stream that holds less than the header declares.
  unu(dir,
      "gzip -c data.raw > data.raw.gz && teem-unu make -h -i data.raw.gz -e gzip -t ushort "
      "-s 16 16 9 -o short.nhdr");
  expectError(dir / "short.nhdr", ErrorCode::Truncated);

  std::string garbled = bytes;
  for (std::size_t i = data + 12; i < garbled.size() - 8; ++i)
    garbled[i] ^= 0x5a;
  writeText(dir / "garbled.nrrd", garbled);
  expectErrorTeemLeaks(dir / "garbled.nrrd", ErrorCode::Corrupt);
  garbled[garbled.size() - 2] ^= 0x5a;  // and the trailer: found before teem reads
  writeText(dir / "garbled2.nrrd", garbled);
  expectError(dir / "garbled2.nrrd", ErrorCode::Corrupt);

  std::string unsigned_ = bytes;  // teem alone would read this as uncompressed bytes
  unsigned_[data] = 'X';
  writeText(dir / "nosignature.nrrd", unsigned_);
  expectError(dir / "nosignature.nrrd", ErrorCode::Corrupt);
}

TEST(NrrdReader, RefusesOtherVoxelTypes) {
  REQUIRE_UNU();
  const fs::path dir = scratchDir("nrrd/types");
  const Shape shape{{4, 4, 4}};
  writeRaw<float>(dir / "data.raw", shape);
  for (const std::string type : {"int", "double", "short"}) {
    unu(dir, "teem-unu make -i data.raw -t " + type + " -s 4 4 2 -o " + type + ".nrrd");
    expectError(dir / (type + ".nrrd"), ErrorCode::Unsupported);
    try {
      read(dir / (type + ".nrrd"));
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find('"' + type + '"'), std::string::npos) << e.what();
    }
  }
}

TEST(NrrdReader, RefusesOtherDimensionsAndAmbiguousChannels) {
  REQUIRE_UNU();
  const fs::path dir = scratchDir("nrrd/dims");
  writeRaw<std::uint8_t>(dir / "data.raw", Shape{{10, 10, 10}});
  unu(dir, "teem-unu make -i data.raw -t uchar -s 25 40 -o flat.nrrd");
  expectError(dir / "flat.nrrd", ErrorCode::Unsupported);
  unu(dir, "teem-unu make -i data.raw -t uchar -s 2 5 5 5 4 -o five.nrrd");
  expectError(dir / "five.nrrd", ErrorCode::Unsupported);
  // A long first axis and no kinds: which axis holds channels is anyone's guess.
  unu(dir, "teem-unu make -i data.raw -t uchar -s 20 5 5 2 -o guess.nrrd");
  expectError(dir / "guess.nrrd", ErrorCode::Unsupported);
  unu(dir, "teem-unu make -i data.raw -t uchar -s 2 5 10 10 -k list space space list -o two.nrrd");
  expectError(dir / "two.nrrd", ErrorCode::Unsupported);
  // 3D with a colour axis is a 2D RGB image, not a volume.
  unu(dir, "teem-unu make -i data.raw -t uchar -s 3 10 10 -k RGB-color space space -o rgb2d.nrrd");
  expectError(dir / "rgb2d.nrrd", ErrorCode::Unsupported);
}

TEST(NrrdReader, ReportsBrokenHeaders) {
  const fs::path dir = scratchDir("nrrd/headers");
  writeText(dir / "garbage.nrrd", "NRRD0004\n\x01\x02garbage here\xff\n\nabcd");
  expectError(dir / "garbage.nrrd", ErrorCode::Unreadable);
  writeText(dir / "sizes.nrrd",
            "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2\nencoding: raw\n\nabcd");
  expectError(dir / "sizes.nrrd", ErrorCode::Inconsistent);
  // teem rejects this only after parsing, when nrrdLoad has closed the file already.
  const std::string kinds =
      "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 1\nkinds: RGB-color space space\n"
      "encoding: raw\n";
  writeText(dir / "kinds.nrrd", kinds + "\nabcd");
  expectErrorTeemLeaks(dir / "kinds.nrrd", ErrorCode::Inconsistent);
  writeText(dir / "kinds.raw", "abcd");
  writeText(dir / "kinds.nhdr", kinds + "data file: kinds.raw\n");
  expectErrorTeemLeaks(dir / "kinds.nhdr", ErrorCode::Inconsistent);
  writeText(dir / "missing.nhdr",
            "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 1\nencoding: raw\n"
            "data file: nothere.raw\n");
  expectError(dir / "missing.nhdr", ErrorCode::NotFound);
  writeText(dir / "magic.nrrd", "NRRD000X\n");
  expectError(dir / "magic.nrrd", ErrorCode::Unreadable);
  expectError(dir / "absent.nrrd", ErrorCode::NotFound);
}

TEST(NrrdReader, ClosesEveryFileItOpens) {
  REQUIRE_UNU();
  ASSERT_TRUE(fs::exists("/proc/self/fd"));
  const fs::path dir = scratchDir("nrrd/files");
  const Shape shape{{5, 4, 3}};
  writeRaw<std::uint8_t>(dir / "data.raw", shape);
  unu(dir, "teem-unu make -i data.raw -t uchar -s" + shape.sizeArgs() + " -o attached.nrrd");
  unu(dir, "teem-unu make -h -i data.raw -t uchar -s" + shape.sizeArgs() + " -o detached.nhdr");
  unu(dir, "teem-unu make -h -i data.raw -t uchar -s 5 4 4 -o short.nhdr");
  unu(dir, "teem-unu make -i data.raw -t uchar -s" + shape.sizeArgs() +
               " | teem-unu save -f nrrd -e gzip -o gzip.nrrd");
  const std::string kinds =
      "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 1\nkinds: RGB-color space space\n"
      "encoding: raw\n";
  writeText(dir / "kinds.nrrd", kinds + "\nabcd");
  writeText(dir / "kinds.nhdr", kinds + "data file: data.raw\n");
  auto openFiles = [] {
    return std::distance(fs::directory_iterator("/proc/self/fd"), fs::directory_iterator());
  };
  const auto before = openFiles();
  for (int i = 0; i < 3; ++i) {
    read(dir / "attached.nrrd");
    read(dir / "detached.nhdr");
    read(dir / "gzip.nrrd");
    expectError(dir / "short.nhdr", ErrorCode::Truncated);
    expectErrorTeemLeaks(dir / "kinds.nrrd", ErrorCode::Inconsistent);
    expectErrorTeemLeaks(dir / "kinds.nhdr", ErrorCode::Inconsistent);
  }
  EXPECT_EQ(openFiles(), before);
}

TEST(NrrdReader, ReadsFromSeveralThreadsAtOnce) {
  REQUIRE_UNU();
  const fs::path dir = scratchDir("nrrd/threads");
  const Shape shape{{6, 5, 4, 2}, 3};
  writeRaw<std::uint16_t>(dir / "data.raw", shape);
  unu(dir, "teem-unu make -i data.raw -t ushort -s" + shape.sizeArgs() +
               " -k space space space list | teem-unu save -f nrrd -e gzip -o good.nrrd");
  writeText(dir / "bad.nrrd", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2\n");
  std::vector<std::thread> threads;
  std::vector<int> failures(4, 0);
  for (std::size_t t = 0; t < failures.size(); ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < 20; ++i) {
        try {
          if (read(dir / "good.nrrd").volume(1).valueAt(5, 4, 3) !=
              valueAt<std::uint16_t>(1, 5, 4, 3))
            ++failures[t];
          read(dir / "bad.nrrd");
          ++failures[t];
        } catch (const Error& e) {
          // Each message must be about its own file: biff is shared by all threads.
          if (e.code() != ErrorCode::Inconsistent ||
              std::string(e.what()).find("parsed 2 values, but dimension is 3") ==
                  std::string::npos)
            ++failures[t];
        }
      }
    });
  }
  for (std::thread& t : threads)
    t.join();
  EXPECT_EQ(failures, std::vector<int>(failures.size(), 0));
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

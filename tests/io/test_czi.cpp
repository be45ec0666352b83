// Zeiss CZI reader, against the files of ../shared/data/formats/czi and small synthetic files
// (tests/fixtures/czi_make_fixtures.py). Voxels are compared with an independent decoding of
// each file by tests/fixtures/czi_decode.py (Python's struct and numpy, the zstd command-line
// tool, jxrlib's JxrDecApp), plane by plane: the sum of the voxels and a position-weighted
// sum, so a plane shifted, mirrored or from another channel does not pass.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "core/Error.h"
#include "io/ReaderRegistry.h"
#include "io/Readers.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

namespace fs = std::filesystem;

const char* const kCellDivision = "CellDivision_T3_Z5_CH2_X240_Y170.czi";
const char* const kMosaic = "S3_1Pos_2Mosaic_T2Z3_CH2_sm.czi";
const char* const kMosaicZstd1 = "S3_1Pos_2Mosaic_T1_Z1_CH1.czi";
const char* const kZstd0 = "newCZI_compressed.czi";

fs::path cziFile(const std::string& name) {
  return test::sharedData() / "formats/czi" / name;
}

fs::path synthetic(const std::string& name) {
  return test::pythonFixture("czi_synthetic", "tests/fixtures/czi_make_fixtures.py") / name;
}

// What czi_decode.py prints of a file.
struct Decoded {
  struct Scene {
    std::string name;
    std::size_t width = 0, height = 0, tiles = 0;
  };
  std::vector<Scene> scenes;
  std::size_t z = 0, c = 0, t = 0;
  // (scene, t, c, z) → "sum hash"
  std::map<std::tuple<std::size_t, std::size_t, std::size_t, std::size_t>, std::string> planes;
};

Decoded decodeIndependently(const fs::path& file) {
  std::string output;
  const int status = test::runCommand(
      test::python() + " " +
          test::shellQuote((test::sourceDir() / "tests/fixtures/czi_decode.py").string()) + " " +
          test::shellQuote(file.string()),
      &output);
  EXPECT_EQ(status, 0) << output;
  Decoded d;
  std::istringstream lines(output);
  std::string line;
  while (std::getline(lines, line)) {
    std::istringstream in(line);
    std::string kind;
    in >> kind;
    if (kind == "scene") {
      Decoded::Scene s;
      std::size_t index = 0;
      in >> index >> s.width >> s.height >> s.tiles >> std::ws;
      std::getline(in, s.name);  // the rest of the line: names may hold spaces
      if (s.name == "-")
        s.name.clear();
      d.scenes.push_back(s);
    } else if (kind == "dims") {
      in >> d.z >> d.c >> d.t;
    } else if (kind == "plane") {
      std::size_t s = 0, t = 0, c = 0, z = 0;
      std::string sum, hash;
      in >> s >> t >> c >> z >> sum >> hash;
      d.planes[{s, t, c, z}] = sum + " " + hash;
    }
  }
  EXPECT_FALSE(d.scenes.empty()) << output;
  return d;
}

// The same digest of plane z of an integer volume as czi_decode.py prints.
template <typename T>
std::string digestOf(const Volume& v, std::size_t z) {
  const auto voxels = v.voxels<T>();
  const std::size_t n = v.extent().x * v.extent().y;
  std::uint64_t sum = 0, hash = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint64_t value = voxels[z * n + i];
    sum += value;
    hash += value * (i % 251 + 1);
  }
  return std::to_string(sum) + " " + std::to_string(hash);
}

std::string digest(const Volume& v, std::size_t z) {
  return v.type() == VoxelType::UInt8 ? digestOf<std::uint8_t>(v, z)
                                      : digestOf<std::uint16_t>(v, z);
}

// Reads every scene of `file` and compares every plane with the independent decoding.
void expectVoxelsMatch(const fs::path& file) {
  const Decoded expected = decodeIndependently(file);
  const std::vector<SeriesInfo> series = listSeries(file);
  ASSERT_EQ(series.size(), expected.scenes.size());
  for (std::size_t s = 0; s < series.size(); ++s) {
    ReadOptions options;
    options.series = s;
    const Dataset d = openDataset(file, options);
    EXPECT_EQ(d.series(), expected.scenes[s].name);
    ASSERT_EQ(d.extent(),
              (Extent{expected.scenes[s].width, expected.scenes[s].height, expected.z}));
    ASSERT_EQ(d.channelCount(), expected.c);
    ASSERT_EQ(d.frameCount(), expected.t);
    std::size_t compared = 0;
    for (std::size_t t = 0; t < expected.t; ++t) {
      for (std::size_t c = 0; c < expected.c; ++c) {
        for (std::size_t z = 0; z < expected.z; ++z) {
          const auto want = expected.planes.find({s, t, c, z});
          ASSERT_NE(want, expected.planes.end());
          EXPECT_EQ(digest(d.volume(c, t), z), want->second)
              << file.filename() << " scene " << s << " t " << t << " c " << c << " z " << z;
          ++compared;
        }
      }
    }
    EXPECT_GT(compared, 0u);
  }
}

void expectColor(const ChannelInfo& channel, glm::vec3 rgb) {
  ASSERT_TRUE(channel.color.has_value()) << channel.name;
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR((*channel.color)[k], rgb[k], 1e-6) << channel.name << " component " << k;
}

bool hasNote(const SeriesInfo& info, const std::string& words) {
  for (const std::string& note : info.notes) {
    if (note.find(words) != std::string::npos)
      return true;
  }
  return false;
}

// Runs `read` and returns the Error it throws (failing the test when it throws none).
template <typename F>
Error errorOf(F&& read) {
  try {
    read();
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "no error thrown";
  return Error(ErrorCode::InvalidArgument, "none");
}

fs::path copyOf(const fs::path& source, const fs::path& target, std::size_t keep) {
  std::ifstream in(source, std::ios::binary);
  std::vector<char> bytes(keep);
  in.read(bytes.data(), static_cast<std::streamsize>(keep));
  std::ofstream out(target, std::ios::binary);
  out.write(bytes.data(), in.gcount());
  return target;
}

void overwrite(const fs::path& file, std::size_t offset, const std::string& bytes) {
  std::fstream f(file, std::ios::binary | std::ios::in | std::ios::out);
  f.seekp(static_cast<std::streamoff>(offset));
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

TEST(CziCellDivision, SizeChannelsSpacing) {
  const Dataset d = openDataset(cziFile(kCellDivision));
  EXPECT_EQ(d.reader(), "czi");
  EXPECT_EQ(d.extent(), (Extent{240, 170, 5}));
  EXPECT_EQ(d.frameCount(), 3u);
  EXPECT_EQ(d.type(), VoxelType::UInt16);
  ASSERT_EQ(d.channelCount(), 2u);
  EXPECT_EQ(d.channels()[0].name, "LED555");
  EXPECT_EQ(d.channels()[1].name, "LED470");
  expectColor(d.channels()[0], {1.0f, 0x7e / 255.0f, 0.0f});  // #FFFF7E00
  expectColor(d.channels()[1], {0.0f, 1.0f, 0x33 / 255.0f});  // #FF00FF33
  EXPECT_NEAR(d.spacing().x, 0.0906, 1e-4);                   // 9.0576674e-08 m
  EXPECT_NEAR(d.spacing().y, 0.0906, 1e-4);
  EXPECT_NEAR(d.spacing().z, 0.32, 1e-9);
  EXPECT_EQ(d.unit(), "µm");
  EXPECT_EQ(d.series(), "");
}

TEST(CziCellDivision, ListsOneSeries) {
  const std::vector<SeriesInfo> series = listSeries(cziFile(kCellDivision));
  ASSERT_EQ(series.size(), 1u);
  EXPECT_EQ(series[0].extent, (Extent{240, 170, 5}));
  EXPECT_EQ(series[0].frames, 3u);
  EXPECT_EQ(series[0].tiles, 1u);
  ASSERT_EQ(series[0].levels.size(), 1u);
  ASSERT_EQ(series[0].channels.size(), 2u);
  EXPECT_EQ(series[0].channels[1].name, "LED470");
  EXPECT_TRUE(hasNote(series[0], "14-bit")) << "ComponentBitCount 14";
}

TEST(CziCellDivision, VoxelsMatchIndependentDecoding) {
  expectVoxelsMatch(cziFile(kCellDivision));
}

TEST(CziMosaic, ListsScenesWithTiles) {
  const std::vector<SeriesInfo> series = listSeries(cziFile(kMosaic));
  ASSERT_EQ(series.size(), 3u);
  const char* const names[] = {"TR1", "P1", "TR2"};
  // The bounding boxes of each scene's tiles (the whole file spans 645×514).
  const Extent extents[] = {{295, 122, 3}, {64, 64, 3}, {352, 237, 3}};
  const std::size_t tiles[] = {10, 1, 17};
  for (std::size_t s = 0; s < 3; ++s) {
    EXPECT_EQ(series[s].name, names[s]);
    EXPECT_EQ(series[s].extent, extents[s]) << names[s];
    EXPECT_EQ(series[s].tiles, tiles[s]) << names[s];
    EXPECT_EQ(series[s].frames, 2u);
    EXPECT_EQ(series[s].type, VoxelType::UInt16);
    ASSERT_EQ(series[s].channels.size(), 2u);
    EXPECT_EQ(series[s].channels[0].name, "DAPI");
    EXPECT_EQ(series[s].channels[1].name, "EGFP");
    expectColor(series[s].channels[0], {0.0f, 0xa1 / 255.0f, 1.0f});  // #FF00A1FF
    EXPECT_NEAR(series[s].spacing.x, 1.6, 1e-9);
    EXPECT_NEAR(series[s].spacing.z, 1.0, 1e-9);
    EXPECT_EQ(series[s].unit, "µm");
    ASSERT_TRUE(series[s].channels[0].displayRange.has_value());
    // DisplaySetting Low 0.0020364, High 0.0576515 of the 16-bit range.
    EXPECT_NEAR(series[s].channels[0].displayRange->x, 0.0020364104691576275 * 65535, 1e-6);
    EXPECT_NEAR(series[s].channels[0].displayRange->y, 0.057651505578748465 * 65535, 1e-6);
  }
  EXPECT_TRUE(hasNote(series[2], "17 mosaic tiles"));
}

TEST(CziMosaic, VoxelsMatchIndependentDecoding) {
  expectVoxelsMatch(cziFile(kMosaic));
}

TEST(CziMosaic, SeriesPastTheLastIsRefused) {
  ReadOptions options;
  options.series = 3;
  const Error e = errorOf([&] { openDataset(cziFile(kMosaic), options); });
  EXPECT_EQ(e.code(), ErrorCode::InvalidArgument);
  EXPECT_NE(std::string(e.what()).find("TR2"), std::string::npos) << e.what();
}

TEST(CziZstd1, VoxelsMatchIndependentDecoding) {
  expectVoxelsMatch(cziFile(kMosaicZstd1));
}

// The Zstd1 file holds the same acquisition as the uncompressed one: its DAPI plane of t 0,
// z 0 equals that of the uncompressed file in every scene, which checks the hi/lo unpacking
// without any zstd decoder but the reader's.
TEST(CziZstd1, EqualsTheUncompressedMosaic) {
  for (std::size_t s = 0; s < 3; ++s) {
    ReadOptions options;
    options.series = s;
    const Dataset packed = openDataset(cziFile(kMosaicZstd1), options);
    const Dataset plain = openDataset(cziFile(kMosaic), options);
    ASSERT_EQ(packed.channelCount(), 1u);
    EXPECT_EQ(packed.channels()[0].name, "DAPI");
    ASSERT_EQ(packed.extent().x, plain.extent().x);
    ASSERT_EQ(packed.extent().y, plain.extent().y);
    const auto a = packed.volume(0, 0).voxels<std::uint16_t>();
    const auto b = plain.volume(0, 0).voxels<std::uint16_t>();
    const std::size_t n = packed.extent().x * packed.extent().y;
    std::size_t nonzero = 0, differ = 0;
    for (std::size_t i = 0; i < n; ++i) {
      nonzero += a[i] != 0;
      differ += a[i] != b[i];
    }
    EXPECT_EQ(differ, 0u) << "scene " << s;
    EXPECT_GT(nonzero, n / 2) << "scene " << s;
  }
}

TEST(CziZstd0, NoScaling) {
  const fs::path file = cziFile(kZstd0);
  const Dataset d = openDataset(file);
  EXPECT_EQ(d.extent(), (Extent{512, 512, 1}));
  EXPECT_EQ(d.type(), VoxelType::UInt16);
  EXPECT_EQ(d.spacing(), glm::dvec3(1.0));
  EXPECT_EQ(d.unit(), "");
  const std::vector<SeriesInfo> series = listSeries(file);
  ASSERT_EQ(series.size(), 1u);
  EXPECT_TRUE(hasNote(series[0], "no voxel size"));
  expectVoxelsMatch(file);
}

TEST(CziProbe, ByContentNotExtension) {
  const fs::path copy = test::scratchDir("czi_probe") / "image.dat";
  fs::copy_file(cziFile(kZstd0), copy);
  EXPECT_EQ(openDataset(copy).reader(), "czi");
  const auto reader = makeCziReader();
  std::vector<std::byte> head(64, std::byte{0});
  EXPECT_FALSE(reader->probe({copy, false, head}));
}

TEST(CziBadInput, TruncatedFileIsNamed) {
  const fs::path source = cziFile(kCellDivision);
  const fs::path cut =
      copyOf(source, test::scratchDir("czi_truncated") / "cut.czi", fs::file_size(source) * 4 / 10);
  const Error e = errorOf([&] { openDataset(cut); });
  EXPECT_EQ(e.code(), ErrorCode::Truncated) << e.what();
  EXPECT_EQ(e.path(), cut);
  EXPECT_NE(std::string(e.what()).find("cut.czi"), std::string::npos) << e.what();
  // The directory and metadata are still there, but the subblocks they list are not.
  const Error listed = errorOf([&] { listSeries(cut); });
  EXPECT_EQ(listed.code(), ErrorCode::Truncated) << listed.what();
}

TEST(CziBadInput, CutInsideTheLastSubblock) {
  const fs::path source = cziFile(kZstd0);  // one subblock at 544, directory after it
  const fs::path cut = copyOf(source, test::scratchDir("czi_cut_data") / "cut.czi", 100'000);
  const Error e = errorOf([&] { makeCziReader()->read(cut, {}); });
  EXPECT_EQ(e.code(), ErrorCode::Truncated) << e.what();
  EXPECT_EQ(e.path(), cut);
}

TEST(CziBadInput, DamagedSegmentId) {
  const fs::path source = cziFile(kCellDivision);
  const fs::path dir = test::scratchDir("czi_damaged");
  // The directory segment at offset 544: "ZISRAWDIRECTORY" → "ZISRAWDIREXTORY".
  const fs::path directory = dir / "directory.czi";
  fs::copy_file(source, directory);
  overwrite(directory, 544 + 10, "X");
  Error e = errorOf([&] { openDataset(directory); });
  EXPECT_EQ(e.code(), ErrorCode::Corrupt) << e.what();
  EXPECT_NE(std::string(e.what()).find("ZISRAWDIRECTORY"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("544"), std::string::npos) << e.what();
  // A subblock's id (the first subblock lies at 526656).
  const fs::path subblock = dir / "subblock.czi";
  fs::copy_file(source, subblock);
  overwrite(subblock, 526656, "GARBAGE");
  e = errorOf([&] { openDataset(subblock); });
  EXPECT_EQ(e.code(), ErrorCode::Corrupt) << e.what();
  EXPECT_NE(std::string(e.what()).find("subblock 0"), std::string::npos) << e.what();
  // The file header: no longer recognised as CZI at all; read directly, a clear Corrupt.
  const fs::path header = dir / "header.czi";
  fs::copy_file(source, header);
  overwrite(header, 0, "ZISRAWFIEL");
  EXPECT_EQ(errorOf([&] { openDataset(header); }).code(), ErrorCode::UnknownFormat);
  e = errorOf([&] { makeCziReader()->read(header, {}); });
  EXPECT_EQ(e.code(), ErrorCode::Corrupt) << e.what();
  EXPECT_NE(std::string(e.what()).find("ZISRAWFILE"), std::string::npos) << e.what();
}

TEST(CziBadInput, DirectoryCountTooLarge) {
  const fs::path file = test::scratchDir("czi_count") / "count.czi";
  fs::copy_file(cziFile(kCellDivision), file);
  overwrite(file, 544 + 32, std::string("\xff\xff\xff\x0f", 4));
  const Error e = errorOf([&] { listSeries(file); });
  EXPECT_EQ(e.code(), ErrorCode::Corrupt) << e.what();
}

TEST(CziBudget, MemoryLimitAndCancel) {
  ReadOptions small;
  small.memoryLimit = 100'000;  // the file's voxels take 2.4 MB
  EXPECT_EQ(errorOf([&] { openDataset(cziFile(kCellDivision), small); }).code(),
            ErrorCode::TooLarge);
  ReadOptions cancel;
  std::size_t calls = 0;
  cancel.progress = [&](double) { return ++calls < 5; };
  EXPECT_EQ(errorOf([&] { openDataset(cziFile(kCellDivision), cancel); }).code(),
            ErrorCode::Cancelled);
  EXPECT_EQ(calls, 5u);
  ReadOptions watch;
  double last = 0;
  watch.progress = [&](double f) {
    EXPECT_GE(f, last);
    last = f;
    return true;
  };
  openDataset(cziFile(kCellDivision), watch);
  EXPECT_DOUBLE_EQ(last, 1.0);
}

TEST(CziSynthetic, OverlappingTilesHigherMWinsAndPyramidSkipped) {
  const fs::path file = synthetic("gray8_mosaic.czi");
  const Dataset d = openDataset(file);
  ASSERT_EQ(d.extent(), (Extent{24, 16, 2}));
  EXPECT_EQ(d.type(), VoxelType::UInt8);
  EXPECT_EQ(d.channels()[0].name, "Grey");
  EXPECT_NEAR(d.spacing().x, 0.5, 1e-12);
  EXPECT_NEAR(d.spacing().z, 0.5, 1e-12);  // no Z distance: the x spacing
  const Volume& v = d.volume(0);
  for (std::size_t z = 0; z < 2; ++z) {
    const double add = static_cast<double>(z);
    EXPECT_EQ(v.valueAt(0, 0, z), 10.0 + add);    // tile M 0 only
    EXPECT_EQ(v.valueAt(8, 5, z), 20.0 + add);    // overlap: M 1
    EXPECT_EQ(v.valueAt(15, 15, z), 20.0 + add);  // overlap: M 1
    EXPECT_EQ(v.valueAt(23, 15, z), 20.0 + add);  // tile M 1 only
  }
  const std::vector<SeriesInfo> series = listSeries(file);
  ASSERT_EQ(series.size(), 1u);
  EXPECT_EQ(series[0].tiles, 2u);
  EXPECT_TRUE(hasNote(series[0], "pyramid"));
  expectVoxelsMatch(file);
}

TEST(CziSynthetic, MissingPlaneIsZeroAndNoted) {
  const fs::path file = synthetic("missing.czi");
  const std::vector<SeriesInfo> series = listSeries(file);
  ASSERT_EQ(series.size(), 2u);
  EXPECT_EQ(series[0].name, "Scene 1");
  EXPECT_EQ(series[1].name, "Scene 2");
  EXPECT_TRUE(hasNote(series[0], "1 plane of 4"));
  ReadOptions second;
  second.series = 1;
  const Dataset d = openDataset(file, second);
  EXPECT_EQ(d.extent(), (Extent{6, 5, 2}));
  EXPECT_EQ(d.volume(1).valueAt(3, 2, 0), 0.0);
  EXPECT_EQ(d.volume(1).valueAt(3, 2, 1), (2 * 6 + 3) * 200.0 + 10 + 1);
  expectVoxelsMatch(file);
}

TEST(CziSynthetic, Bgr24IsReadAsRgbChannels) {
  const fs::path file = synthetic("bgr24.czi");
  const Dataset d = openDataset(file);
  ASSERT_EQ(d.channelCount(), 3u);
  EXPECT_EQ(d.channels()[0].name, "R");
  EXPECT_EQ(d.channels()[2].name, "B");
  expectColor(d.channels()[0], {1.0f, 0.0f, 0.0f});
  // Stored B = 1 + i, G = 2 + i, R = 3 + i for pixel i.
  EXPECT_EQ(d.volume(0).valueAt(5, 2, 0), 3.0 + 21);
  EXPECT_EQ(d.volume(1).valueAt(5, 2, 0), 2.0 + 21);
  EXPECT_EQ(d.volume(2).valueAt(5, 2, 0), 1.0 + 21);
  expectVoxelsMatch(file);
}

TEST(CziSynthetic, JpegXr) {
  expectVoxelsMatch(synthetic("jxr_gray16.czi"));
  expectVoxelsMatch(synthetic("jxr_bgr24.czi"));
  const Dataset d = openDataset(synthetic("jxr_gray16.czi"));
  EXPECT_EQ(d.volume(0).valueAt(5, 3, 0), (3 * 24 + 5) * 97.0);  // lossless
  const Dataset rgb = openDataset(synthetic("jxr_bgr24.czi"));
  // The encoded image's R of pixel (5, 3) is ((3 * 24 + 5) * 3) * 7 modulo 256.
  EXPECT_EQ(rgb.volume(0).valueAt(5, 3, 0), static_cast<double>(((3 * 24 + 5) * 3 * 7) % 256));
}

// jxrlib on damaged data: an Error naming the file, or (where the damage still decodes) an
// image; never a crash or another exception.
TEST(CziSynthetic, DamagedJpegXr) {
  const fs::path source = synthetic("jxr_gray16.czi");
  const fs::path dir = test::scratchDir("czi_bad_jxr");
  const std::size_t data = 544 + 32 + 256;  // the first subblock's pixels
  const std::pair<std::size_t, std::size_t> ranges[] = {{4, 30}, {40, 300}, {0, 8}};
  for (std::size_t k = 0; k < std::size(ranges); ++k) {
    const fs::path file = dir / ("bad" + std::to_string(k) + ".czi");
    fs::copy_file(source, file);
    std::string noise;
    for (std::size_t i = ranges[k].first; i < ranges[k].second; ++i)
      noise += static_cast<char>((i * 7919 + k * 31) & 0xff);
    overwrite(file, data + ranges[k].first, noise);
    try {
      const Dataset d = openDataset(file);
      EXPECT_EQ(d.extent(), (Extent{24, 13, 1}));
    } catch (const Error& e) {
      EXPECT_EQ(e.path(), file) << e.what();
    }
  }
}

// A JPEG-XR stream on which jxrlib itself reads out of bounds and crashes
// (found by fuzzing): decoded in the helper process, it costs an error
// naming the file and the subblock, and the next file decodes as before.
TEST(CziSynthetic, AStreamThatCrashesTheDecoderIsAnError) {
  const fs::path file = test::sourceDir() / "tests/fixtures/fuzz/czi/jxrlib-decode-segv";
  const Error e = errorOf([&] { openDataset(file); });
  EXPECT_EQ(e.code(), ErrorCode::Corrupt);
  EXPECT_EQ(e.path(), file);
  EXPECT_NE(std::string(e.what()).find("subblock 0"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("jxrlib"), std::string::npos) << e.what();
  const Dataset d = openDataset(synthetic("jxr_gray16.czi"));
  EXPECT_EQ(d.volume(0).valueAt(5, 3, 0), (3 * 24 + 5) * 97.0);
}

TEST(CziSynthetic, UnsupportedPixelTypeAndCompressionAreNamed) {
  Error e = errorOf([&] { openDataset(synthetic("bgra32.czi")); });
  EXPECT_EQ(e.code(), ErrorCode::Unsupported);
  EXPECT_NE(std::string(e.what()).find("Bgra32"), std::string::npos) << e.what();
  e = errorOf([&] { openDataset(synthetic("lzw.czi")); });
  EXPECT_EQ(e.code(), ErrorCode::Unsupported);
  EXPECT_NE(std::string(e.what()).find("LZW"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("subblock 0"), std::string::npos) << e.what();
}

TEST(CziSynthetic, BitCountPastAnyIntegerIsIgnored) {
  const fs::path file = synthetic("huge_bits.czi");
  const std::vector<SeriesInfo> series = listSeries(file);
  ASSERT_EQ(series.size(), 1u);
  EXPECT_EQ(series[0].type, VoxelType::UInt16);
  EXPECT_FALSE(hasNote(series[0], "-bit data")) << "ComponentBitCount 1e10";
  const Dataset d = openDataset(file);
  EXPECT_EQ(d.volume(0).valueAt(3, 3, 0), 257.0);
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

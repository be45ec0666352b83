// The Leica LIF reader against the real files of ../shared/data/formats/lif and small files of
// the layouts they lack (tests/fixtures/lif_make.py). Voxels are compared with an independent
// decoding by tests/fixtures/lif_decode.py (numpy strided views of the memory blocks).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/Dataset.h"
#include "core/Error.h"
#include "io/ReaderRegistry.h"
#include "io/Readers.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

namespace fs = std::filesystem;

fs::path tileScan() {
  return test::sharedData() / "formats/lif/PR2729_frameOrderCombinedScanTypes.lif";
}
fs::path sweep() {
  return test::sharedData() / "formats/lif/LeicaLASX_wavelength-sweep_example.lif";
}
fs::path synthetic() {
  return test::pythonFixture("lif-synthetic", "tests/fixtures/lif_make.py") / "synthetic_v1.lif";
}

// What lif_decode.py makes of `file`.
nlohmann::json decode(const fs::path& file) {
  std::string output;
  const int status = test::runCommand(
      test::python() + " " +
          test::shellQuote((test::sourceDir() / "tests/fixtures/lif_decode.py").string()) + " " +
          test::shellQuote(file.string()) + " 2>&1",
      &output);
  EXPECT_EQ(status, 0) << output;
  return nlohmann::json::parse(output, nullptr, false);
}

ReadOptions seriesOption(std::size_t index) {
  ReadOptions options;
  options.series = index;
  return options;
}

bool hasNote(const SeriesInfo& info, const std::string& text) {
  return std::any_of(info.notes.begin(), info.notes.end(),
                     [&](const std::string& n) { return n.find(text) != std::string::npos; });
}

struct Sums {
  double sum = 0, weighted = 0;
};

Sums sumsOf(const Volume& v) {
  Sums s;
  const Extent e = v.extent();
  for (std::size_t z = 0; z < e.z; ++z) {
    for (std::size_t y = 0; y < e.y; ++y) {
      for (std::size_t x = 0; x < e.x; ++x) {
        const double value = v.valueAt(x, y, z);
        s.sum += value;
        s.weighted += value * static_cast<double>((7 * x + 13 * y + 31 * z) % 101);
      }
    }
  }
  return s;
}

// Every channel and time point of `d` has the sums the decoding gives for `series`.
void expectVoxels(const Dataset& d, const nlohmann::json& series) {
  ASSERT_EQ(d.extent(), (Extent{series["extent"][0], series["extent"][1], series["extent"][2]}));
  ASSERT_EQ(d.channelCount(), series["channels"].get<std::size_t>());
  ASSERT_EQ(d.frameCount(), series["frames"].get<std::size_t>());
  ASSERT_EQ(series["volumes"].size(), d.channelCount() * d.frameCount());
  for (const auto& expected : series["volumes"]) {
    const std::size_t c = expected["c"], t = expected["t"];
    const Volume& v = d.volume(c, t);
    const Sums got = sumsOf(v);
    const double sum = expected["sum"], weighted = expected["weighted"];
    EXPECT_NEAR(got.sum, sum, 1e-6 * std::max(1.0, std::abs(sum))) << "c " << c << " t " << t;
    EXPECT_NEAR(got.weighted, weighted, 1e-6 * std::max(1.0, std::abs(weighted)))
        << "c " << c << " t " << t;
    const Extent e = v.extent();
    EXPECT_EQ(v.valueAt(0, 0, 0), expected["first"].get<double>());
    EXPECT_EQ(v.valueAt(e.x - 1, e.y - 1, e.z - 1), expected["last"].get<double>());
  }
}

std::vector<char> fileBytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void writeBytes(const fs::path& file, const std::vector<char>& bytes) {
  std::ofstream out(file, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

TEST(Lif, ProbeRecognisesContentNotExtension) {
  const fs::path dir = test::scratchDir("lif-probe");
  const fs::path renamed = dir / "tilescan.dat";
  fs::copy_file(tileScan(), renamed);
  EXPECT_EQ(ReaderRegistry::instance().readerFor(renamed).name(), "lif");
  const std::vector<char> bytes = fileBytes(tileScan());
  const auto reader = makeLifReader();
  ProbeInput input{tileScan(), false, {reinterpret_cast<const std::byte*>(bytes.data()), 512}};
  EXPECT_TRUE(reader->probe(input));
  std::vector<char> other(bytes.begin(), bytes.begin() + 512);
  other[8] = 0;  // the 0x2A mark
  input.head = {reinterpret_cast<const std::byte*>(other.data()), other.size()};
  EXPECT_FALSE(reader->probe(input));
}

TEST(Lif, TileScanListsEachTileAsASeries) {
  const std::vector<SeriesInfo> list = listSeries(tileScan());
  ASSERT_EQ(list.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) {
    const SeriesInfo& s = list[k];
    EXPECT_EQ(s.name, "TileScan_001 tile " + std::to_string(k + 1));
    EXPECT_EQ(s.extent, (Extent{64, 64, 3}));
    EXPECT_EQ(s.frames, 2u);
    EXPECT_EQ(s.type, VoxelType::UInt8);
    EXPECT_EQ(s.tiles, 1u);
    ASSERT_EQ(s.levels.size(), 1u);
    EXPECT_NEAR(s.spacing.x, 250.0 / 63, 1e-9);  // Length 2.5e-4 m over 64 pixels
    EXPECT_NEAR(s.spacing.y, 250.0 / 63, 1e-9);
    EXPECT_NEAR(s.spacing.z, 12.45523 / 2, 1e-6);  // |−1.245523e-5 m| over 3 planes
    EXPECT_EQ(s.unit, "µm");
    ASSERT_EQ(s.channels.size(), 2u);
    EXPECT_EQ(s.channels[0].name, "Green");
    EXPECT_EQ(s.channels[1].name, "Red");
    EXPECT_EQ(s.channels[0].color, glm::vec3(0, 1, 0));
    EXPECT_EQ(s.channels[1].color, glm::vec3(1, 0, 0));
    EXPECT_TRUE(hasNote(s, "z descends")) << "series " << k;
    EXPECT_TRUE(hasNote(s, "tile " + std::to_string(k + 1) + " of 4")) << "series " << k;
  }
  EXPECT_TRUE(hasNote(list[1], "field x 0, y 1"));
  EXPECT_TRUE(hasNote(list[2], "field x 1, y 0"));
}

TEST(Lif, TileScanVoxelsMatchIndependentDecoding) {
  const nlohmann::json expected = decode(tileScan());
  ASSERT_TRUE(expected.is_array());
  ASSERT_EQ(expected.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) {
    SCOPED_TRACE("tile " + std::to_string(k + 1));
    const Dataset d = openDataset(tileScan(), seriesOption(k));
    EXPECT_EQ(d.reader(), "lif");
    EXPECT_EQ(d.series(), expected[k]["name"].get<std::string>());
    EXPECT_EQ(d.type(), VoxelType::UInt8);
    EXPECT_EQ(d.unit(), "µm");
    EXPECT_NEAR(d.spacing().z, 6.228, 1e-3);
    expectVoxels(d, expected[k]);
  }
  // Tiles 1 and 2 differ (the second is flipped), so a tile offset that is ignored shows.
  const Dataset one = openDataset(tileScan(), seriesOption(0));
  const Dataset two = openDataset(tileScan(), seriesOption(1));
  EXPECT_NE(one.volume(0).valueAt(0, 0, 0), two.volume(0).valueAt(0, 0, 0));
}

TEST(Lif, WavelengthSweepReadsLambdaAxesAsChannels) {
  const std::vector<SeriesInfo> list = listSeries(sweep());
  ASSERT_EQ(list.size(), 3u);
  EXPECT_EQ(list[0].name, "x_y_lambdaEmi");
  EXPECT_EQ(list[1].name, "x_y_lambdaExc");
  EXPECT_EQ(list[2].name, "x_y_z_t_lambdaEmi");
  EXPECT_EQ(list[0].extent, (Extent{64, 64, 1}));
  EXPECT_EQ(list[1].extent, (Extent{64, 64, 1}));
  EXPECT_EQ(list[2].extent, (Extent{64, 64, 11}));
  EXPECT_EQ(list[0].channels.size(), 20u);
  EXPECT_EQ(list[1].channels.size(), 15u);
  EXPECT_EQ(list[2].channels.size(), 10u);
  EXPECT_EQ(list[0].frames, 1u);
  EXPECT_EQ(list[2].frames, 2u);
  // Origin 550 nm, Length 190 nm over 20 steps; excitation from 490 nm in 5 nm steps.
  EXPECT_EQ(list[0].channels[0].name, "λ 550 nm");
  EXPECT_EQ(list[0].channels[1].name, "λ 560 nm");
  EXPECT_EQ(list[0].channels[19].name, "λ 740 nm");
  EXPECT_EQ(list[1].channels[0].name, "λex 490 nm");
  EXPECT_EQ(list[1].channels[14].name, "λex 560 nm");
  EXPECT_EQ(list[2].channels[9].name, "λ 595 nm");
  EXPECT_EQ(list[0].channels[5].color, glm::vec3(0, 1, 0));  // the channel's LUT
  EXPECT_TRUE(hasNote(list[0], "the emission λ axis (20 steps"));
  EXPECT_TRUE(hasNote(list[1], "the excitation λ axis (15 steps"));
  EXPECT_FALSE(hasNote(list[2], "z descends"));
  for (const SeriesInfo& s : list) {
    EXPECT_NEAR(s.spacing.x, 0.1048, 1e-4);
    EXPECT_NEAR(s.spacing.y, 0.1048, 1e-4);
    EXPECT_EQ(s.type, VoxelType::UInt8);
  }
  EXPECT_NEAR(list[2].spacing.z, 0.5002, 1e-4);
}

TEST(Lif, WavelengthSweepVoxelsMatchIndependentDecoding) {
  const nlohmann::json expected = decode(sweep());
  ASSERT_TRUE(expected.is_array());
  ASSERT_EQ(expected.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    SCOPED_TRACE(expected[k]["name"].get<std::string>());
    const Dataset d = openDataset(sweep(), seriesOption(k));
    EXPECT_EQ(d.series(), expected[k]["name"].get<std::string>());
    expectVoxels(d, expected[k]);
  }
}

TEST(Lif, StreamedTimePointsEqualTheWholeRead) {
  ReadOptions options = seriesOption(2);
  const Dataset whole = openDataset(sweep(), options);
  const auto reader = makeLifReader();
  std::optional<Dataset> streamed = reader->openStreamed(sweep(), options, 1 << 30);
  ASSERT_TRUE(streamed.has_value());
  EXPECT_TRUE(streamed->isStreamed());
  EXPECT_EQ(streamed->frameCount(), 2u);
  EXPECT_EQ(streamed->extent(), whole.extent());
  for (std::size_t t = 0; t < 2; ++t) {
    streamed->showFrame(t);
    for (std::size_t c = 0; c < whole.channelCount(); ++c) {
      const auto a = whole.volume(c, t).bytes();
      const auto b = streamed->volume(c, t).bytes();
      ASSERT_EQ(a.size(), b.size());
      EXPECT_TRUE(std::equal(a.begin(), a.end(), b.begin())) << "c " << c << " t " << t;
    }
  }
  EXPECT_FALSE(reader->openStreamed(sweep(), seriesOption(0), 1 << 30).has_value());
}

TEST(Lif, SyntheticLayoutsXzScanFloatsAndRefusals) {
  const fs::path file = synthetic();
  const std::vector<SeriesInfo> list = listSeries(file);
  ASSERT_EQ(list.size(), 3u);  // "Folder/empty" has no voxels and is left out
  EXPECT_EQ(list[0].name, "Folder/xz_u16");
  EXPECT_EQ(list[1].name, "float_t");
  EXPECT_EQ(list[2].name, "rotation");
  EXPECT_EQ(list[0].extent, (Extent{20, 7, 1}));
  EXPECT_EQ(list[0].type, VoxelType::UInt16);
  EXPECT_NEAR(list[0].spacing.x, 1.0, 1e-9);
  EXPECT_NEAR(list[0].spacing.y, 0.5, 1e-9);  // the z step
  EXPECT_TRUE(hasNote(list[0], "XZ scan"));
  EXPECT_TRUE(hasNote(list[0], "12-bit"));
  ASSERT_EQ(list[0].channels.size(), 2u);
  EXPECT_EQ(list[0].channels[0].color, glm::vec3(1, 0, 1));
  EXPECT_EQ(list[0].channels[1].color, glm::vec3(0, 1, 1));
  EXPECT_EQ(list[1].type, VoxelType::Float32);
  EXPECT_EQ(list[1].frames, 3u);
  EXPECT_EQ(list[1].spacing, glm::dvec3(1.0, 1.0, 2.0));
  EXPECT_TRUE(hasNote(list[2], "cannot be read"));

  const nlohmann::json expected = decode(file);
  ASSERT_TRUE(expected.is_array());
  ASSERT_EQ(expected.size(), 3u);
  for (std::size_t k = 0; k < 2; ++k) {
    SCOPED_TRACE(list[k].name);
    const Dataset d = openDataset(file, seriesOption(k));
    EXPECT_EQ(d.type(), list[k].type);
    expectVoxels(d, expected[k]);
  }
  try {
    openDataset(file, seriesOption(2));
    FAIL() << "a dimension of id 6 was read";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::Unsupported);
    EXPECT_NE(std::string(e.what()).find("synthetic_v1.lif"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("id 6"), std::string::npos) << e.what();
  }
}

TEST(Lif, ProgressReachesOneAndCancels) {
  ReadOptions options = seriesOption(2);
  double last = 0;
  int calls = 0;
  options.progress = [&](double f) {
    last = f;
    ++calls;
    return true;
  };
  openDataset(sweep(), options);
  EXPECT_DOUBLE_EQ(last, 1.0);
  EXPECT_EQ(calls, 11 * 10 * 2);  // planes
  options.progress = [](double) { return false; };
  try {
    openDataset(sweep(), options);
    FAIL() << "not cancelled";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::Cancelled);
  }
}

// Reading `file` throws an Error of `code` whose message names it.
void expectError(const fs::path& file, const ReadOptions& options, ErrorCode code) {
  try {
    openDataset(file, options);
    FAIL() << file << " was read";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), code) << e.what();
    EXPECT_NE(std::string(e.what()).find(file.filename().string()), std::string::npos) << e.what();
  }
}

TEST(Lif, TruncatedCopiesAreErrorsNamingTheFile) {
  const fs::path dir = test::scratchDir("lif-truncated");
  const std::vector<char> bytes = fileBytes(sweep());
  // Within the last image's voxels, within its block header, and within the XML header.
  const std::size_t cuts[] = {bytes.size() - 1000, 248841 - 10, 20000};
  for (std::size_t cut : cuts) {
    SCOPED_TRACE("cut at " + std::to_string(cut));
    const fs::path file = dir / ("cut_" + std::to_string(cut) + ".lif");
    writeBytes(file, {bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(cut)});
    expectError(file, seriesOption(2), ErrorCode::Truncated);
  }
  // The images before the cut still read.
  const fs::path early = dir / ("cut_" + std::to_string(cuts[0]) + ".lif");
  EXPECT_EQ(openDataset(early, seriesOption(0)).channelCount(), 20u);
}

TEST(Lif, DamagedXmlHeaderIsCorrupt) {
  const fs::path dir = test::scratchDir("lif-damaged");
  std::vector<char> bytes = fileBytes(tileScan());
  // Overwrite 40 UTF-16 characters in the middle of the XML with '<'.
  for (std::size_t i = 0; i < 40; ++i) {
    bytes[13 + 2 * (3000 + i)] = '<';
    bytes[13 + 2 * (3000 + i) + 1] = 0;
  }
  const fs::path file = dir / "damaged.lif";
  writeBytes(file, bytes);
  expectError(file, {}, ErrorCode::Corrupt);
  try {
    listSeries(file);
    FAIL() << "listed";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::Corrupt);
  }
}

TEST(Lif, SeriesPastTheLastIsInvalidArgument) {
  expectError(tileScan(), seriesOption(4), ErrorCode::InvalidArgument);
  expectError(sweep(), seriesOption(3), ErrorCode::InvalidArgument);
}

TEST(Lif, MemoryLimitIsCheckedBeforeReading) {
  ReadOptions options = seriesOption(2);
  options.memoryLimit = 100000;  // the series holds 64 × 64 × 11 × 10 × 2 bytes
  expectError(sweep(), options, ErrorCode::TooLarge);
}

// A LIF (version 1) of the given images and no memory blocks: enough to list its series and
// to be refused before any voxel is read.
fs::path writeLif(const fs::path& file, const std::string& images) {
  const std::string xml =
      "<LMSDataContainerHeader Version=\"1\"><Element Name=\"made\"><Data><Experiment/></Data>"
      "<Memory Size=\"0\" MemoryBlockID=\"MemBlock_1\"/><Children>" +
      images + "</Children></Element></LMSDataContainerHeader>";
  std::vector<char> bytes;
  auto put = [&](std::int32_t v) {
    const char* p = reinterpret_cast<const char*>(&v);
    bytes.insert(bytes.end(), p, p + 4);
  };
  const auto characters = static_cast<std::int32_t>(xml.size());
  put(0x70);
  put(5 + 2 * characters);
  bytes.push_back(0x2A);
  put(characters);
  for (char c : xml) {  // ASCII as UTF-16LE
    bytes.push_back(c);
    bytes.push_back('\0');
  }
  writeBytes(file, bytes);
  return file;
}

std::string lifImage(const std::string& name, const std::string& size,
                     const std::string& dimensions) {
  return "<Element Name=\"" + name +
         "\"><Data><Image><ImageDescription><Channels><ChannelDescription DataType=\"0\" "
         "Resolution=\"8\" LUTName=\"Gray\" BytesInc=\"0\"/></Channels><Dimensions>" +
         dimensions + "</Dimensions></ImageDescription></Image></Data><Memory Size=\"" + size +
         "\" MemoryBlockID=\"MemBlock_2\"/><Children/></Element>";
}

std::string lifDim(int id, const std::string& count, const std::string& inc) {
  return "<DimensionDescription DimID=\"" + std::to_string(id) + "\" NumberOfElements=\"" + count +
         "\" Origin=\"0\" Length=\"1e-06\" Unit=\"m\" BytesInc=\"" + inc + "\"/>";
}

// The error reading series `index` of `file` throws (failing the test when it throws none).
Error readError(const fs::path& file, std::size_t index) {
  try {
    (void)openDataset(file, seriesOption(index));
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "series " << index << " of " << file << " was read";
  return Error(ErrorCode::InvalidArgument, "no error");
}

TEST(Lif, HugeChannelAndTileCountsAreRefusedBeforeTheirListsAreBuilt) {
  const fs::path dir = test::scratchDir("lif_counts");
  // An emission λ axis of 2^30 steps would make 2^30 channels; a tile scan of 2^30 tiles as
  // many series.
  const fs::path file =
      writeLif(dir / "counts.lif",
               lifImage("lambda", "4096", lifDim(1, "4", "1") + lifDim(5, "1073741824", "0")) +
                   lifImage("mosaic", "4096", lifDim(1, "4", "1") + lifDim(10, "1073741824", "0")));
  const std::vector<SeriesInfo> list = listSeries(file);
  ASSERT_EQ(list.size(), 2u);
  EXPECT_TRUE(hasNote(list[0], "cannot be read"));
  EXPECT_TRUE(hasNote(list[1], "cannot be read"));
  for (std::size_t k = 0; k < 2; ++k) {
    const Error e = readError(file, k);
    EXPECT_EQ(e.code(), ErrorCode::Unsupported);
    EXPECT_EQ(e.path(), file);
    EXPECT_NE(e.reason().find("1073741824"), std::string::npos) << e.reason();
  }
}

TEST(Lif, TileOffsetsThatWrapAreRefused) {
  // Tiles 2^60 + 1 bytes apart in a block said to hold 2^62: tile 17 starts at 16 × (2^60 + 1)
  // = 2^64 + 16, which wraps to 16 in 64 bits and would pass the bounds check.
  const fs::path file =
      writeLif(test::scratchDir("lif_wrap") / "wrap.lif",
               lifImage("mosaic", "4611686018427387904",
                        lifDim(1, "4", "1") + lifDim(10, "17", "1152921504606846977")));
  const std::vector<SeriesInfo> list = listSeries(file);
  ASSERT_EQ(list.size(), 17u);
  EXPECT_FALSE(hasNote(list[0], "cannot be read"));
  EXPECT_TRUE(hasNote(list[16], "cannot be read"));
  const Error e = readError(file, 16);
  EXPECT_EQ(e.code(), ErrorCode::Inconsistent);
  EXPECT_EQ(e.path(), file);
  EXPECT_NE(e.reason().find("tile 17"), std::string::npos) << e.reason();
  EXPECT_NE(e.reason().find("reaches past"), std::string::npos) << e.reason();
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

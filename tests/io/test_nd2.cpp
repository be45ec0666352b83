// The Nikon ND2 reader against the real file of ../shared/data/formats/nd2 (its expected
// sizes, channels and spacings from the data README) and against an independent decoding of
// its voxels (tests/fixtures/nd2_decode.py, numpy and zlib), plus damaged copies of it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/Error.h"
#include "io/ReaderRegistry.h"
#include "io/Readers.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace {

namespace fs = std::filesystem;

fs::path clusterFile() {
  return test::sharedData() / "formats/nd2/cluster.nd2";
}

fs::path decodedFixture() {
  return test::pythonFixture("nd2_decode", "tests/fixtures/nd2_decode.py");
}

std::vector<char> fileBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

fs::path writeFile(const fs::path& path, const std::vector<char>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return path;
}

// The error a read of `path` throws; fails the test when it throws none.
Error readError(const fs::path& path, const ReadOptions& options = {}) {
  try {
    (void)openDataset(path, options);
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "reading " << path << " threw nothing";
  return Error(ErrorCode::InvalidArgument, "no error");
}

// Checks every volume of `d` against the independent decoding.
void expectDecodedVoxels(const Dataset& d) {
  std::ifstream in(decodedFixture() / "cluster.json");
  ASSERT_TRUE(in) << "the decoding fixture did not run";
  const nlohmann::json expected = nlohmann::json::parse(in);
  ASSERT_EQ(expected["volumes"].size(), 6u);
  for (const auto& e : expected["volumes"]) {
    const std::size_t c = e["c"], t = e["t"];
    SCOPED_TRACE("channel " + std::to_string(c) + ", time point " + std::to_string(t));
    const Volume& v = d.volume(c, t);
    const auto voxels = v.voxels<std::uint16_t>();
    std::uint64_t sum = 0, weighted = 0, max = 0;
    for (std::size_t i = 0; i < voxels.size(); ++i) {
      sum += voxels[i];
      weighted += static_cast<std::uint64_t>(voxels[i]) * (i + 1);
      max = std::max<std::uint64_t>(max, voxels[i]);
    }
    EXPECT_EQ(sum, e["sum"].get<std::uint64_t>());
    EXPECT_EQ(weighted, e["weighted"].get<std::uint64_t>());
    EXPECT_EQ(max, e["max"].get<std::uint64_t>());
    for (const auto& s : e["samples"]) {
      const std::size_t x = s[0], y = s[1], z = s[2];
      EXPECT_EQ(v.valueAt(x, y, z), s[3].get<double>()) << "at " << x << "," << y << "," << z;
    }
  }
}

TEST(Nd2, ProbeTakesTheContentNotTheName) {
  const auto reader = makeNd2Reader();
  const std::vector<char> bytes = fileBytes(clusterFile());
  ASSERT_GT(bytes.size(), 512u);
  const std::span<const std::byte> head(reinterpret_cast<const std::byte*>(bytes.data()), 512);
  EXPECT_TRUE(reader->probe({"renamed.bin", false, head}));
  const unsigned char tiff[8] = {'I', 'I', 42, 0, 8, 0, 0, 0};
  EXPECT_FALSE(reader->probe({"fake.nd2", false, std::as_bytes(std::span(tiff))}));
  // The JPEG 2000 kind is taken only with the .nd2 name, to be refused clearly.
  const unsigned char jp2[12] = {0, 0, 0, 0x0C, 'j', 'P', ' ', ' ', 0x0D, 0x0A, 0x87, 0x0A};
  EXPECT_TRUE(reader->probe({"old.nd2", false, std::as_bytes(std::span(jp2))}));
  EXPECT_FALSE(reader->probe({"picture.jp2", false, std::as_bytes(std::span(jp2))}));
}

TEST(Nd2, ClusterSeriesListing) {
  const std::vector<SeriesInfo> series = listSeries(clusterFile());
  ASSERT_EQ(series.size(), 1u);
  const SeriesInfo& s = series[0];
  EXPECT_EQ(s.extent, (Extent{38, 31, 10}));
  EXPECT_EQ(s.frames, 3u);
  EXPECT_EQ(s.type, VoxelType::UInt16);
  EXPECT_NEAR(s.spacing.x, 0.1678, 1e-4);
  EXPECT_NEAR(s.spacing.y, 0.1678, 1e-4);
  EXPECT_DOUBLE_EQ(s.spacing.z, 0.5);
  EXPECT_EQ(s.unit, "µm");
  ASSERT_EQ(s.channels.size(), 2u);
  EXPECT_EQ(s.channels[0].name, "5-FAM/pH 9.0");
  EXPECT_EQ(s.channels[1].name, "FM 4-64/2% CHAPS");
  // uiColor 0x0FE978 (green) and 0x0001FE (red), stored as 0xBBGGRR.
  ASSERT_TRUE(s.channels[0].color && s.channels[1].color);
  EXPECT_NEAR(s.channels[0].color->g, 233.0f / 255.0f, 1e-6);
  EXPECT_NEAR(s.channels[0].color->r, 120.0f / 255.0f, 1e-6);
  EXPECT_NEAR(s.channels[1].color->r, 254.0f / 255.0f, 1e-6);
  EXPECT_NEAR(s.channels[1].color->b, 0.0f, 1e-6);
  EXPECT_EQ(s.levels.size(), 1u);
  EXPECT_EQ(s.tiles, 1u);
  bool bitsNote = false, orderNote = false;
  for (const std::string& note : s.notes) {
    bitsNote |= note.find("12 of the 16 bits") != std::string::npos;
    orderNote |= note.find("3 time points × 10 z planes") != std::string::npos;
  }
  EXPECT_TRUE(bitsNote);
  EXPECT_TRUE(orderNote);
}

TEST(Nd2, ClusterReadsThroughTheRegistry) {
  const Dataset d = openDataset(clusterFile());
  EXPECT_EQ(d.reader(), "nd2");
  EXPECT_EQ(d.extent(), (Extent{38, 31, 10}));
  EXPECT_EQ(d.channelCount(), 2u);
  EXPECT_EQ(d.frameCount(), 3u);
  EXPECT_EQ(d.type(), VoxelType::UInt16);
  EXPECT_NEAR(d.spacing().x, 0.1678, 1e-4);
  EXPECT_DOUBLE_EQ(d.spacing().z, 0.5);
  EXPECT_EQ(d.unit(), "µm");
  EXPECT_EQ(d.channels()[1].name, "FM 4-64/2% CHAPS");
  EXPECT_TRUE(d.series().empty());  // one position
}

TEST(Nd2, ClusterVoxelsMatchAnIndependentDecoding) {
  expectDecodedVoxels(openDataset(clusterFile()));
}

TEST(Nd2, ZlibFramesMatchTheSameDecoding) {
  const fs::path copy = decodedFixture() / "cluster_zlib.nd2";
  ASSERT_TRUE(fs::exists(copy));
  const Dataset d = openDataset(copy);
  EXPECT_EQ(d.extent(), (Extent{38, 31, 10}));
  expectDecodedVoxels(d);
  bool zlibNote = false;
  const std::vector<SeriesInfo> series = listSeries(copy);
  ASSERT_EQ(series.size(), 1u);
  for (const std::string& note : series[0].notes)
    zlibNote |= note.find("zlib") != std::string::npos;
  EXPECT_TRUE(zlibNote);
}

TEST(Nd2, XmlMetadataAndStagePositions) {
  // Made by the fixture: 3 stage positions, the third marked invalid, of 3 planes each.
  const fs::path file = decodedFixture() / "positions_xml.nd2";
  const std::vector<SeriesInfo> series = listSeries(file);
  ASSERT_EQ(series.size(), 2u);
  EXPECT_EQ(series[0].name, "A1");
  EXPECT_EQ(series[1].name, "Position 2");
  EXPECT_EQ(series[1].extent, (Extent{8, 6, 3}));
  EXPECT_EQ(series[1].type, VoxelType::UInt8);
  ReadOptions options;
  options.series = 1;
  const Dataset d = openDataset(file, options);
  EXPECT_EQ(d.series(), "Position 2");
  EXPECT_EQ(d.frameCount(), 1u);
  ASSERT_EQ(d.channelCount(), 1u);
  EXPECT_EQ(d.channels()[0].name, "DAPI");
  ASSERT_TRUE(d.channels()[0].color);
  EXPECT_EQ(*d.channels()[0].color, glm::vec3(0.0f, 0.0f, 1.0f));  // 0xFF0000 is BGR
  EXPECT_DOUBLE_EQ(d.spacing().x, 0.25);
  EXPECT_DOUBLE_EQ(d.spacing().z, 2.0);
  EXPECT_EQ(d.unit(), "µm");
  // Rows are padded to 12 bytes; voxel (x, y, z) of position p is 100 p + 10 z + x + y.
  const Volume& v = d.volume(0);
  for (std::size_t z = 0; z < 3; ++z) {
    for (std::size_t y = 0; y < 6; ++y) {
      for (std::size_t x = 0; x < 8; ++x)
        ASSERT_EQ(v.valueAt(x, y, z), static_cast<double>(100 + 10 * z + x + y)) << x << y << z;
    }
  }
  options.series = 2;
  EXPECT_EQ(readError(file, options).code(), ErrorCode::InvalidArgument);
}

TEST(Nd2, StreamedTimePointsEqualTheWholeRead) {
  const Dataset whole = openDataset(clusterFile());
  ReadOptions options;
  options.streamFrames = true;
  options.frameBudget = 1;  // the least: two time points
  Dataset streamed = openDataset(clusterFile(), options);
  ASSERT_TRUE(streamed.isStreamed());
  ASSERT_EQ(streamed.frameCount(), 3u);
  for (std::size_t t = 0; t < 3; ++t) {
    streamed.showFrame(t);
    for (std::size_t c = 0; c < 2; ++c) {
      const auto a = whole.volume(c, t).bytes();
      const auto b = streamed.volume(c, t).bytes();
      ASSERT_EQ(a.size(), b.size());
      EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size()), 0) << "c " << c << " t " << t;
    }
  }
}

TEST(Nd2, ProgressAndCancel) {
  ReadOptions options;
  std::vector<double> fractions;
  options.progress = [&](double f) {
    fractions.push_back(f);
    return true;
  };
  (void)makeNd2Reader()->read(clusterFile(), options);
  ASSERT_EQ(fractions.size(), 30u);
  EXPECT_DOUBLE_EQ(fractions.back(), 1.0);
  options.progress = [](double f) { return f < 0.5; };
  EXPECT_EQ(readError(clusterFile(), options).code(), ErrorCode::Cancelled);
}

TEST(Nd2, MemoryLimitIsTooLarge) {
  ReadOptions options;
  options.memoryLimit = 10000;  // the file's voxels take 141,360 bytes
  const Error e = readError(clusterFile(), options);
  EXPECT_EQ(e.code(), ErrorCode::TooLarge);
  EXPECT_EQ(e.path(), clusterFile());
}

TEST(Nd2, SeriesPastTheLastIsInvalidArgument) {
  ReadOptions options;
  options.series = 1;
  const Error e = readError(clusterFile(), options);
  EXPECT_EQ(e.code(), ErrorCode::InvalidArgument);
  EXPECT_EQ(makeNd2Reader()->listSeries(clusterFile(), {}).size(), 1u);
  try {
    (void)makeNd2Reader()->read(clusterFile(), options);
    ADD_FAILURE() << "series 1 was read";
  } catch (const Error& direct) {
    EXPECT_EQ(direct.code(), ErrorCode::InvalidArgument);
  }
}

TEST(Nd2, TruncatedCopyNamesTheFileAndTheMissingChunkMap) {
  std::vector<char> bytes = fileBytes(clusterFile());
  bytes.resize(bytes.size() * 6 / 10);
  const fs::path cut = writeFile(test::scratchDir("nd2_truncated") / "cut.nd2", bytes);
  const Error e = readError(cut);
  EXPECT_EQ(e.code(), ErrorCode::Truncated);
  EXPECT_EQ(e.path(), cut);
  EXPECT_NE(e.reason().find("chunk map"), std::string::npos) << e.reason();
  EXPECT_THROW((void)listSeries(cut), Error);
}

TEST(Nd2, DamagedChunkMapIsAClearError) {
  const std::vector<char> original = fileBytes(clusterFile());
  const fs::path dir = test::scratchDir("nd2_damaged");
  // The offset of the chunk map, in the last 8 bytes, pointed into the middle of a chunk.
  {
    std::vector<char> bytes = original;
    const std::uint64_t offset = 100;
    std::memcpy(bytes.data() + bytes.size() - 8, &offset, 8);
    const fs::path path = writeFile(dir / "map_offset.nd2", bytes);
    const Error e = readError(path);
    EXPECT_EQ(e.code(), ErrorCode::Corrupt);
    EXPECT_EQ(e.path(), path);
    EXPECT_NE(e.reason().find("chunk map"), std::string::npos) << e.reason();
  }
  // The chunk map's entry for the image attributes moved by one byte.
  {
    std::vector<char> bytes = original;
    const std::string key = "ImageAttributesLV!";
    const auto at = std::search(bytes.rbegin(), bytes.rend(), key.rbegin(), key.rend());
    ASSERT_NE(at, bytes.rend());
    const std::size_t entry = static_cast<std::size_t>(bytes.rend() - at);  // past the '!'
    std::uint64_t offset = 0;
    std::memcpy(&offset, bytes.data() + entry, 8);
    ++offset;
    std::memcpy(bytes.data() + entry, &offset, 8);
    const fs::path path = writeFile(dir / "entry.nd2", bytes);
    const Error e = readError(path);
    EXPECT_EQ(e.code(), ErrorCode::Corrupt);
    EXPECT_NE(e.reason().find("ImageAttributesLV!"), std::string::npos) << e.reason();
  }
  // The chunk map's offset past the end of the file.
  {
    std::vector<char> bytes = original;
    const std::uint64_t offset = bytes.size() * 4;
    std::memcpy(bytes.data() + bytes.size() - 8, &offset, 8);
    const Error e = readError(writeFile(dir / "past_end.nd2", bytes));
    EXPECT_EQ(e.code(), ErrorCode::Corrupt);
  }
}

TEST(Nd2, DamagedMetadataIsAClearError) {
  // The level of the image attributes claims more bytes than its chunk holds.
  std::vector<char> bytes = fileBytes(clusterFile());
  const std::string name = "SLxImageAttributes";
  std::u16string wide(name.begin(), name.end());
  const char* w = reinterpret_cast<const char*>(wide.data());
  const auto at = std::search(bytes.begin(), bytes.end(), w, w + wide.size() * 2);
  ASSERT_NE(at, bytes.end());
  const std::size_t length = static_cast<std::size_t>(at - bytes.begin()) + wide.size() * 2 + 2 + 4;
  const std::uint64_t huge = 1u << 30;
  std::memcpy(bytes.data() + length, &huge, 8);
  const fs::path path = writeFile(test::scratchDir("nd2_metadata") / "attributes.nd2", bytes);
  const Error e = readError(path);
  EXPECT_EQ(e.code(), ErrorCode::Corrupt);
  EXPECT_EQ(e.path(), path);
  EXPECT_NE(e.reason().find("ImageAttributesLV!"), std::string::npos) << e.reason();
}

TEST(Nd2, Jpeg2000KindIsUnsupported) {
  std::vector<char> bytes(4096, '\0');
  const unsigned char jp2[12] = {0, 0, 0, 0x0C, 'j', 'P', ' ', ' ', 0x0D, 0x0A, 0x87, 0x0A};
  std::memcpy(bytes.data(), jp2, sizeof jp2);
  const fs::path path = writeFile(test::scratchDir("nd2_jp2") / "old.nd2", bytes);
  const Error e = readError(path);
  EXPECT_EQ(e.code(), ErrorCode::Unsupported);
  EXPECT_EQ(e.path(), path);
  EXPECT_NE(e.reason().find("JPEG 2000"), std::string::npos) << e.reason();
}

}  // namespace
}  // namespace fluxel

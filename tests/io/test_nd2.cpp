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
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/Error.h"
#include "io/ReaderRegistry.h"
#include "io/Readers.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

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

// ---------------------------------------------------------------------------------------------
// Small files made here: a chunk map over the given chunks, metadata in the XML encoding.

template <typename T>
std::string le(T value) {
  std::string out(sizeof(T), '\0');
  std::memcpy(out.data(), &value, sizeof(T));
  return out;
}

std::string chunk(const std::string& name, const std::string& body) {
  return le<std::uint32_t>(0x0ABECEDA) +
         le<std::uint32_t>(static_cast<std::uint32_t>(name.size())) +
         le<std::uint64_t>(body.size()) + name + body;
}

fs::path writeNd2(const fs::path& path,
                  const std::vector<std::pair<std::string, std::string>>& chunks) {
  const std::string signature = "ND2 CHUNK MAP SIGNATURE 0000001!";
  std::string out = chunk("ND2 FILE SIGNATURE CHUNK NAME01!", "Ver3.0");
  std::string map;
  for (const auto& [name, body] : chunks) {
    map += name + le<std::uint64_t>(out.size()) + le<std::uint64_t>(body.size());
    out += chunk(name, body);
  }
  map += signature + le<std::uint64_t>(0);
  const std::uint64_t mapAt = out.size();
  out += chunk("ND2 FILEMAP SIGNATURE NAME 0001!", map) + signature + le<std::uint64_t>(mapAt);
  return writeFile(path, std::vector<char>(out.begin(), out.end()));
}

std::string xmlItem(const std::string& name, const std::string& runtype, const std::string& value) {
  return "<" + name + " runtype=\"" + runtype + "\" value=\"" + value + "\"/>";
}

std::string xmlVariant(const std::string& body) {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?><variant version=\"1.0\">" + body +
         "</variant>";
}

// Image attributes of `width`×`height` pixels of one 8-bit component, in `frames` frames.
std::string xmlAttributes(const std::string& comp, const std::string& widthBytes,
                          const std::string& compression, std::size_t frames = 1) {
  return xmlVariant(
      "<SLxImageAttributes runtype=\"SLxImageAttributes\">" + xmlItem("uiWidth", "lx_uint32", "4") +
      xmlItem("uiWidthBytes", "lx_uint32", widthBytes) + xmlItem("uiHeight", "lx_uint32", "2") +
      xmlItem("uiComp", "lx_uint32", comp) + xmlItem("uiBpcInMemory", "lx_uint32", "8") +
      xmlItem("uiSequenceCount", "lx_uint32", std::to_string(frames)) +
      xmlItem("eCompression", "lx_int32", compression) + "</SLxImageAttributes>");
}

// Frame chunks of 4×2 pixels of one 8-bit component, voxel (x, y) of frame f = 10 f + x + y.
void addFrames(std::vector<std::pair<std::string, std::string>>& chunks, std::size_t frames) {
  for (std::size_t f = 0; f < frames; ++f) {
    std::string pixels(8, '\0');
    for (std::size_t i = 0; i < 8; ++i)
      pixels[i] = static_cast<char>(10 * f + i % 4 + i / 4);
    chunks.emplace_back("ImageDataSeq|" + std::to_string(f) + "!", std::string(8, '\0') + pixels);
  }
}

Error seriesError(const fs::path& path) {
  try {
    (void)listSeries(path);
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "listing " << path << " threw nothing";
  return Error(ErrorCode::InvalidArgument, "no error");
}

TEST(Nd2, MadeFileReads) {
  // The helpers above make a file the reader takes, so the damaged ones below fail for their
  // damage alone.
  std::vector<std::pair<std::string, std::string>> chunks = {
      {"ImageAttributes!", xmlAttributes("1", "4", "2", 2)}};
  addFrames(chunks, 2);
  const fs::path path = writeNd2(test::scratchDir("nd2_made") / "made.nd2", chunks);
  const Dataset d = openDataset(path);
  EXPECT_EQ(d.extent(), (Extent{4, 2, 1}));
  ASSERT_EQ(d.frameCount(), 2u);
  EXPECT_EQ(d.volume(0, 1).valueAt(3, 1, 0), 14.0);
}

TEST(Nd2, LevelItemsStayInsideTheirLevel) {
  // Repeated 24-byte levels, each holding a byte array that claims every byte left to the end
  // of the chunk: read over the whole chunk, each would copy the rest of it (memory growing
  // with the square of the chunk's size); read over its level, the first is refused.
  const std::size_t records = 20000;
  std::string body;
  for (std::size_t k = 0; k < records; ++k) {
    const std::uint64_t left = (records - k) * 24 - 24;
    body += std::string("\x0B\x00", 2) + le<std::uint32_t>(0) + le<std::uint64_t>(24) +
            std::string("\x09\x00", 2) + le<std::uint64_t>(left);
  }
  std::vector<std::pair<std::string, std::string>> chunks = {{"ImageAttributesLV!", body}};
  const fs::path path = writeNd2(test::scratchDir("nd2_levels") / "levels.nd2", chunks);
  const Error e = seriesError(path);
  EXPECT_EQ(e.code(), ErrorCode::Corrupt);
  EXPECT_EQ(e.path(), path);
  EXPECT_NE(e.reason().find("byte array"), std::string::npos) << e.reason();
}

TEST(Nd2, OutOfRangeNumbersAreNotConverted) {
  const fs::path dir = test::scratchDir("nd2_numbers");
  // A compression that is no number: refused, not read as some code.
  {
    std::vector<std::pair<std::string, std::string>> chunks = {
        {"ImageAttributes!", xmlAttributes("1", "4", "nan")}};
    addFrames(chunks, 1);
    const fs::path path = writeNd2(dir / "compression.nd2", chunks);
    const Error e = seriesError(path);
    EXPECT_EQ(e.code(), ErrorCode::Corrupt);
    EXPECT_EQ(e.path(), path);
    EXPECT_NE(e.reason().find("compression"), std::string::npos) << e.reason();
  }
  // A loop of type 1e30 (no kind) and a colour stored as −1.
  {
    const std::string experiment = xmlVariant(
        "<SLxExperiment runtype=\"SLxExperiment\">" + xmlItem("eType", "lx_int32", "1e30") +
        "<uLoopPars runtype=\"SLxTimeLoopPars\">" + xmlItem("uiCount", "lx_uint32", "3") +
        "</uLoopPars></SLxExperiment>");
    const std::string planes = xmlVariant(
        "<SLxPictureMetadata runtype=\"SLxPictureMetadata\"><sPicturePlanes>"
        "<sPlaneNew runtype=\"CLxListVariant\"><a0>" +
        xmlItem("sDescription", "CLxStringW", "GFP") + xmlItem("uiColor", "lx_int32", "-1") +
        "</a0></sPlaneNew></sPicturePlanes></SLxPictureMetadata>");
    std::vector<std::pair<std::string, std::string>> chunks = {
        {"ImageAttributes!", xmlAttributes("1", "4", "2", 3)},
        {"ImageMetadata!", experiment},
        {"ImageMetadataSeq|0!", planes}};
    addFrames(chunks, 3);
    const fs::path path = writeNd2(dir / "loop.nd2", chunks);
    const std::vector<SeriesInfo> series = listSeries(path);
    ASSERT_EQ(series.size(), 1u);
    EXPECT_EQ(series[0].frames, 3u);
    bool unknownLoop = false;
    for (const std::string& note : series[0].notes) {
      unknownLoop |= note.find("does not know (type 0") != std::string::npos;
      EXPECT_EQ(note.find("2147483648"), std::string::npos) << note;
    }
    EXPECT_TRUE(unknownLoop);
    ASSERT_EQ(series[0].channels.size(), 1u);
    ASSERT_TRUE(series[0].channels[0].color);
    EXPECT_EQ(*series[0].channels[0].color, glm::vec3(1.0f));  // the low 24 bits: white
    const Dataset d = openDataset(path);
    EXPECT_EQ(d.volume(0, 2).valueAt(1, 1, 0), 22.0);
  }
}

TEST(Nd2, HugeCountsAreRefusedBeforeTheListsAreBuilt) {
  const fs::path dir = test::scratchDir("nd2_counts");
  // 999,999,999,999 components per pixel would make as many channels.
  {
    const fs::path path = writeNd2(dir / "components.nd2",
                                   {{"ImageAttributes!", xmlAttributes("999999999999", "0", "2")}});
    const Error e = seriesError(path);
    EXPECT_EQ(e.code(), ErrorCode::Unsupported);
    EXPECT_EQ(e.path(), path);
    EXPECT_NE(e.reason().find("999999999999 components"), std::string::npos) << e.reason();
  }
  // Two nested XY loops of 300 points each: 90,000 positions.
  {
    std::string points;
    for (int i = 0; i < 300; ++i)
      points += "<p" + std::to_string(i) + " runtype=\"SLxStagePosition\">" +
                xmlItem("dPosX", "double", std::to_string(i)) + "</p" + std::to_string(i) + ">";
    auto loop = [&](const std::string& inner) {
      return "<SLxExperiment runtype=\"SLxExperiment\">" + xmlItem("eType", "lx_int32", "2") +
             "<uLoopPars runtype=\"SLxXYPosLoopPars\"><Points runtype=\"CLxListVariant\">" +
             points + "</Points></uLoopPars>" + inner + "</SLxExperiment>";
    };
    const std::string experiment =
        xmlVariant(loop("<ppNextLevelEx runtype=\"CLxListVariant\"><i0000000000>" + loop("") +
                        "</i0000000000></ppNextLevelEx>"));
    const fs::path path =
        writeNd2(dir / "positions.nd2", {{"ImageAttributes!", xmlAttributes("1", "4", "2", 90000)},
                                         {"ImageMetadata!", experiment}});
    const Error e = seriesError(path);
    EXPECT_EQ(e.code(), ErrorCode::Unsupported);
    EXPECT_EQ(e.path(), path);
    EXPECT_NE(e.reason().find("90000 stage positions"), std::string::npos) << e.reason();
  }
}

TEST(Nd2, PaddedRowsCountAgainstTheMemoryBudget) {
  // Rows said to take 10^9 bytes (the pixels need 4), one compressed frame of 10^6 bytes,
  // which the expansion limit lets make 10^9: the frame buffer is checked before it is made.
  std::vector<std::pair<std::string, std::string>> chunks = {
      {"ImageAttributes!", xmlAttributes("1", "1000000000", "0")},
      {"ImageDataSeq|0!", std::string(8 + 1000000, '\x01')}};
  const fs::path path = writeNd2(test::scratchDir("nd2_rows") / "rows.nd2", chunks);
  ReadOptions options;
  options.memoryLimit = 64u << 20;
  const Error e = readError(path, options);
  EXPECT_EQ(e.code(), ErrorCode::TooLarge);
  EXPECT_EQ(e.path(), path);
  // Rows shorter than their pixels are refused.
  chunks[0].second = xmlAttributes("1", "3", "2");
  const fs::path short_ = writeNd2(test::scratchDir("nd2_rows") / "short.nd2", chunks);
  EXPECT_EQ(seriesError(short_).code(), ErrorCode::Inconsistent);
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

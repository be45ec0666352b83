// OME-Zarr stores: written by zarr-python (tests/fixtures/make_zarr_fixtures.py,
// each with the voxels it must read as, written by NumPy beside it), a
// sharded Zarr v3 array written from the specification, and the real stores
// of ../shared/data (ome-zarr-py's NGFF 0.5 and bioformats2raw's layout).
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <numeric>

#include <nlohmann/json.hpp>

#include "core/Error.h"
#include "io/ReaderRegistry.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

namespace fs = std::filesystem;

class OmeZarr : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = test::pythonFixture("zarr", "tests/fixtures/make_zarr_fixtures.py");
    std::ifstream in(dir_ / "manifest.json");
    manifest_ = nlohmann::json::parse(in);
  }
  static fs::path dir_;
  static nlohmann::json manifest_;

  // The voxels NumPy wrote for `name`: (t, c, z, y, x), little-endian.
  static std::vector<std::byte> truth(const std::string& name) {
    const fs::path file = dir_ / (name + ".raw");
    std::vector<std::byte> bytes(fs::file_size(file));
    std::ifstream(file, std::ios::binary)
        .read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    return bytes;
  }

  // Every voxel of every channel and time point equals NumPy's.
  static void expectVoxels(const Dataset& d, const std::string& name) {
    const std::vector<std::byte> raw = truth(name);
    const std::size_t bytes = d.volume(0).byteSize();
    ASSERT_EQ(raw.size(), bytes * d.channelCount() * d.frameCount());
    for (std::size_t t = 0; t < d.frameCount(); ++t) {
      for (std::size_t c = 0; c < d.channelCount(); ++c) {
        const auto v = d.volume(c, t).bytes();
        EXPECT_EQ(std::memcmp(v.data(), raw.data() + (t * d.channelCount() + c) * bytes, bytes), 0)
            << name << " t " << t << " c " << c;
      }
    }
  }
};

fs::path OmeZarr::dir_;
nlohmann::json OmeZarr::manifest_;

TEST_F(OmeZarr, EachCodecAndLayoutReadsTheVoxelsNumPyWrote) {
  for (const char* name : {"blosc_tczyx.ome.zarr", "gzip_czyx_be.ome.zarr", "zlib_zyx_f4.ome.zarr",
                           "zstd_labels_i4.ome.zarr", "bare.zarr", "sharded_v3.zarr"}) {
    SCOPED_TRACE(name);
    const nlohmann::json& m = manifest_[name];
    const Dataset d = openDataset(dir_ / name);
    EXPECT_EQ(d.reader(), "ome-zarr");
    EXPECT_EQ(d.extent(), (Extent{m["x"], m["y"], m["z"]}));
    EXPECT_EQ(d.channelCount(), m["c"].get<std::size_t>());
    EXPECT_EQ(d.frameCount(), m["t"].get<std::size_t>());
    EXPECT_EQ(toString(d.type()), m["type"].get<std::string>());
    for (int a = 0; a < 3; ++a)
      EXPECT_NEAR(d.spacing()[a], m["spacing"][a].get<double>(), 1e-9) << "axis " << a;
    EXPECT_EQ(d.unit(), m["unit"].get<std::string>());
    expectVoxels(d, name);
  }
}

TEST_F(OmeZarr, OmeroChannelsGiveNamesColoursAndDisplayRanges) {
  const Dataset d = openDataset(dir_ / "blosc_tczyx.ome.zarr");
  ASSERT_EQ(d.channelCount(), 2u);
  EXPECT_EQ(d.channels()[0].name, "GFP");
  EXPECT_EQ(d.channels()[1].name, "DAPI");
  EXPECT_EQ(d.channels()[0].color.value(), glm::vec3(0, 1, 0));
  EXPECT_EQ(d.channels()[1].color.value(), glm::vec3(0, 0, 1));
  EXPECT_EQ(d.channels()[0].displayRange.value(), glm::dvec2(100, 3000));
  EXPECT_EQ(d.channels()[1].displayRange.value(), glm::dvec2(5, 2500));
}

TEST_F(OmeZarr, LevelsAreListedAndReadByNumberOrByMemory) {
  const fs::path store = dir_ / "blosc_tczyx.ome.zarr";
  const std::vector<SeriesInfo> series = listSeries(store);
  ASSERT_EQ(series.size(), 1u);
  ASSERT_EQ(series[0].levels.size(), 2u);
  EXPECT_EQ(series[0].levels[0], (Extent{45, 33, 7}));
  EXPECT_EQ(series[0].levels[1], (Extent{23, 17, 7}));
  EXPECT_EQ(series[0].channels[1].name, "DAPI");

  ReadOptions one;
  one.level = 1;
  const Dataset coarse = openDataset(store, one);
  EXPECT_EQ(coarse.extent(), (Extent{23, 17, 7}));
  EXPECT_DOUBLE_EQ(coarse.spacing().x, 0.5);  // 0.25 µm × 2
  // Level 1 is level 0 taken every other voxel in x and y (as written).
  const Dataset fine = openDataset(store);
  for (std::size_t z = 0; z < 7; ++z)
    for (std::size_t y = 0; y < 17; ++y)
      for (std::size_t x = 0; x < 23; ++x)
        ASSERT_EQ(coarse.volume(1, 1).valueAt(x, y, z), fine.volume(1, 1).valueAt(2 * x, 2 * y, z));

  // A memory limit that level 0 (2 × 2 × 7 × 33 × 45 × 2 bytes) exceeds.
  ReadOptions tight;
  tight.memoryLimit = 60000;
  EXPECT_EQ(openDataset(store, tight).extent(), (Extent{23, 17, 7}));
  tight.memoryLimit = 1000;
  try {
    (void)openDataset(store, tight);
    FAIL() << "no level fits";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::TooLarge);
  }
  ReadOptions none;
  none.level = 2;
  try {
    (void)openDataset(store, none);
    FAIL() << "level 2 does not exist";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::InvalidArgument);
    EXPECT_NE(std::string(e.what()).find("level 2"), std::string::npos) << e.what();
  }
}

TEST_F(OmeZarr, PlateFieldsAreSeries) {
  const fs::path store = dir_ / "plate.ome.zarr";
  const std::vector<SeriesInfo> series = listSeries(store);
  const nlohmann::json& fields = manifest_["plate.ome.zarr"]["fields"];
  ASSERT_EQ(series.size(), fields.size());
  for (std::size_t i = 0; i < series.size(); ++i) {
    SCOPED_TRACE(series[i].name);
    ASSERT_TRUE(fields.contains(series[i].name));
    ReadOptions pick;
    pick.series = i;
    const Dataset d = openDataset(store, pick);
    EXPECT_EQ(d.series(), series[i].name);
    EXPECT_EQ(d.volume(0).valueAt(3, 4, 1), fields[series[i].name].get<double>());
  }
  ReadOptions past;
  past.series = series.size();
  try {
    (void)openDataset(store, past);
    FAIL() << "no such series";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::InvalidArgument);
    EXPECT_NE(std::string(e.what()).find("A/1, field 0"), std::string::npos) << e.what();
  }
}

TEST_F(OmeZarr, TimeSeriesStreamTheSameVoxels) {
  ReadOptions streamed;
  streamed.streamFrames = true;
  streamed.frameBudget = 1;  // two time points at most
  Dataset d = openDataset(dir_ / "blosc_tczyx.ome.zarr", streamed);
  ASSERT_TRUE(d.isStreamed());
  const Dataset whole = openDataset(dir_ / "blosc_tczyx.ome.zarr");
  for (std::size_t t : {1u, 0u}) {
    d.showFrame(t);
    for (std::size_t c = 0; c < 2; ++c) {
      const std::span<const std::byte> a = d.volume(c, t).bytes(), b = whole.volume(c, t).bytes();
      EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size()), 0) << "t " << t << " c " << c;
    }
  }
}

// A copy of a store with one file changed by `edit`.
fs::path damagedCopy(const fs::path& store, const std::string& name,
                     const std::function<void(const fs::path&)>& edit) {
  const fs::path copy = test::scratchDir("zarr-" + name) / store.filename();
  fs::copy(store, copy, fs::copy_options::recursive);
  // The shared data are read-only; the copy is ours to change and remove.
  fs::permissions(copy, fs::perms::owner_all, fs::perm_options::add);
  for (const auto& entry : fs::recursive_directory_iterator(copy))
    fs::permissions(entry.path(), fs::perms::owner_read | fs::perms::owner_write,
                    fs::perm_options::add);
  edit(copy);
  return copy;
}

void expectError(const fs::path& store, ErrorCode code, const std::string& words,
                 const ReadOptions& options = {}) {
  try {
    (void)openDataset(store, options);
    FAIL() << "opened " << store;
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), code) << e.what();
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(store.filename().string()), std::string::npos) << e.what();
  }
}

TEST_F(OmeZarr, DamagedStoresAreNamed) {
  const fs::path store = dir_ / "blosc_tczyx.ome.zarr";
  // A chunk cut short: Blosc's header says more than is there.
  expectError(damagedCopy(store, "cut",
                          [](const fs::path& s) { fs::resize_file(s / "0" / "0.0.0.0.0", 40); }),
              ErrorCode::Corrupt, "0.0.0.0.0");
  // Metadata that are not JSON.
  expectError(damagedCopy(store, "json",
                          [](const fs::path& s) {
                            std::ofstream(s / "0" / ".zarray") << "{\"shape\": [1, 2";
                          }),
              ErrorCode::Corrupt, "not valid JSON");
  // A compressor this version does not know.
  expectError(damagedCopy(store, "codec",
                          [](const fs::path& s) {
                            std::ifstream in(s / "0" / ".zarray");
                            nlohmann::json j = nlohmann::json::parse(in);
                            j["compressor"] = {{"id", "lzma"}};
                            std::ofstream(s / "0" / ".zarray") << j.dump();
                          }),
              ErrorCode::Unsupported, "lzma");
  // Axes that disagree with the array.
  expectError(damagedCopy(store, "axes",
                          [](const fs::path& s) {
                            std::ifstream in(s / ".zattrs");
                            nlohmann::json j = nlohmann::json::parse(in);
                            j["multiscales"][0]["axes"].erase(0);
                            std::ofstream(s / ".zattrs") << j.dump();
                          }),
              ErrorCode::Inconsistent, "axes");
  // A member of the wrong kind.
  expectError(damagedCopy(store, "kind",
                          [](const fs::path& s) {
                            std::ifstream in(s / "0" / ".zarray");
                            nlohmann::json j = nlohmann::json::parse(in);
                            j["order"] = 1;
                            std::ofstream(s / "0" / ".zarray") << j.dump();
                          }),
              ErrorCode::Corrupt, "wrong kind");
  // A shape whose voxels overflow a 64-bit count, read at a level named.
  ReadOptions levelZero;
  levelZero.level = 0;
  expectError(damagedCopy(store, "huge",
                          [](const fs::path& s) {
                            std::ifstream in(s / "0" / ".zarray");
                            nlohmann::json j = nlohmann::json::parse(in);
                            j["shape"] = {1, 1, 4294967296, 4294967296, 4294967296};
                            std::ofstream(s / "0" / ".zarray") << j.dump();
                          }),
              ErrorCode::TooLarge, "blosc_tczyx", levelZero);
  // A folder that is a Zarr group but no image.
  expectError(damagedCopy(store, "group", [](const fs::path& s) { fs::remove(s / ".zattrs"); }),
              ErrorCode::UnknownFormat, "no multiscales");
}

TEST_F(OmeZarr, FillValuesOutOfRangeAndNestedShardsAreHandled) {
  // A fill value below uint16's range: the missing chunk reads as 0.
  const fs::path filled = damagedCopy(dir_ / "blosc_tczyx.ome.zarr", "fill", [](const fs::path& s) {
    std::ifstream in(s / "0" / ".zarray");
    nlohmann::json j = nlohmann::json::parse(in);
    j["fill_value"] = -1;
    std::ofstream(s / "0" / ".zarray") << j.dump();
  });
  const Dataset d = openDataset(filled);
  // The dropped chunk (t 1, c 0, z 4.., y 16.., x 32..).
  EXPECT_EQ(d.volume(0, 1).valueAt(40, 20, 5), 0.0);
  // Shards inside shards are refused by name.
  expectError(
      damagedCopy(dir_ / "sharded_v3.zarr", "nested",
                  [](const fs::path& s) {
                    std::ifstream in(s / "zarr.json");
                    nlohmann::json j = nlohmann::json::parse(in);
                    nlohmann::json& inner = j["codecs"][0]["configuration"]["codecs"];
                    inner = {{{"name", "sharding_indexed"},
                              {"configuration", {{"chunk_shape", {0, 0, 0}}, {"codecs", inner}}}}};
                    std::ofstream(s / "zarr.json") << j.dump();
                  }),
      ErrorCode::Unsupported, "nested sharding");
  // A series of a bioformats2raw store without its multiscales.
  expectError(damagedCopy(test::sharedData() / "formats/ome-zarr/fake-series-2.zarr", "series",
                          [](const fs::path& s) { std::ofstream(s / "0" / ".zattrs") << "{}"; }),
              ErrorCode::Corrupt, "no multiscale image");
}

TEST(OmeZarrShared, NgffFiveZarrThreeWithZstd) {
  const fs::path store = test::sharedData() / "formats/ome-zarr/5d_dataset_v5.ome.zarr";
  const std::vector<SeriesInfo> series = listSeries(store);
  ASSERT_EQ(series.size(), 1u);
  EXPECT_EQ(series[0].name, "image");
  ASSERT_EQ(series[0].levels.size(), 2u);
  EXPECT_EQ(series[0].levels[1], (Extent{32, 32, 8}));
  const Dataset d = openDataset(store);
  EXPECT_EQ(d.extent(), (Extent{64, 64, 16}));
  EXPECT_EQ(d.channelCount(), 3u);
  EXPECT_EQ(d.frameCount(), 4u);
  EXPECT_EQ(d.type(), VoxelType::UInt8);
  EXPECT_EQ(d.channels()[1].name, "NLStdTomato");
  EXPECT_EQ(d.channels()[1].color.value(), glm::vec3(1, 0, 0));
  EXPECT_EQ(d.channels()[0].displayRange.value(), glm::dvec2(3, 246));
  // Level 1's chunks are larger than the array: its voxels still read.
  ReadOptions coarse;
  coarse.level = 1;
  const Dataset small = openDataset(store, coarse);
  EXPECT_EQ(small.extent(), (Extent{32, 32, 8}));
  EXPECT_DOUBLE_EQ(small.spacing().z, 2.0);
  std::uint64_t sum = 0, sumFine = 0;
  for (std::uint8_t v : small.volume(0, 3).voxels<std::uint8_t>())
    sum += v;
  for (std::uint8_t v : d.volume(0, 3).voxels<std::uint8_t>())
    sumFine += v;
  EXPECT_GT(sum, 0u);
  // A coarser level of the same picture: about an eighth of the sum.
  EXPECT_NEAR(static_cast<double>(sum) * 8.0 / static_cast<double>(sumFine), 1.0, 0.25);
}

TEST(OmeZarrShared, Bioformats2rawSeriesWithBloscLz4) {
  const fs::path store = test::sharedData() / "formats/ome-zarr/fake-series-2.zarr";
  const std::vector<SeriesInfo> series = listSeries(store);
  ASSERT_EQ(series.size(), 2u);
  EXPECT_EQ(series[0].name, "series");
  EXPECT_EQ(series[1].name, "series 2");
  for (std::size_t i = 0; i < 2; ++i) {
    ReadOptions pick;
    pick.series = i;
    const Dataset d = openDataset(store, pick);
    EXPECT_EQ(d.extent(), (Extent{512, 512, 1}));
    EXPECT_EQ(d.series(), series[i].name);
    const auto v = d.volume(0).voxels<std::uint8_t>();
    EXPECT_GT(std::accumulate(v.begin(), v.end(), std::uint64_t{0}), 0u);
  }
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

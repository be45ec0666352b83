// Files written by other tools (tifffile, libtiff's tiffcp) open with exactly
// the voxel values and metadata that were written.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/Error.h"
#include "io/FixtureManifest.h"
#include "io/ReadOptions.h"
#include "io/ReaderRegistry.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

namespace fs = std::filesystem;

class TiffFixtures : public ::testing::TestWithParam<std::string> {
 public:
  static void SetUpTestSuite() {
    fixtures_ = test::FixtureManifest::load("tiff", "tests/fixtures/make_tiff_fixtures.py");
    dir_ = fixtures_.dir;
  }

 protected:
  static const nlohmann::json& find(const std::string& name) { return fixtures_.find(name); }
  static test::FixtureManifest fixtures_;
  static fs::path dir_;
};

test::FixtureManifest TiffFixtures::fixtures_;
fs::path TiffFixtures::dir_;

std::vector<char> readAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST_P(TiffFixtures, OpensWithExactValuesAndMetadata) {
  const nlohmann::json& c = find(GetParam());
  ASSERT_FALSE(c.is_null());
  const Dataset d = openDataset(dir_ / c["file"].get<std::string>());

  EXPECT_EQ(d.reader(), c["reader"].get<std::string>());
  const Extent e = d.extent();
  EXPECT_EQ(e.x, c["size"][0].get<std::size_t>());
  EXPECT_EQ(e.y, c["size"][1].get<std::size_t>());
  EXPECT_EQ(e.z, c["size"][2].get<std::size_t>());
  ASSERT_EQ(d.channelCount(), c["channels"].get<std::size_t>());
  ASSERT_EQ(d.frameCount(), c["frames"].get<std::size_t>());
  EXPECT_EQ(toString(d.type()), c["type"].get<std::string>());
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(d.spacing()[a], c["spacing"][a].get<double>(), 1e-6 * c["spacing"][a].get<double>())
        << "axis " << a;
  }
  EXPECT_EQ(d.unit(), c["unit"].get<std::string>());
  if (!c["names"].is_null()) {
    for (std::size_t ch = 0; ch < d.channelCount(); ++ch) {
      EXPECT_EQ(d.channels()[ch].name, c["names"][ch].get<std::string>());
    }
  }
  if (!c["colors"].is_null()) {
    for (std::size_t ch = 0; ch < d.channelCount(); ++ch) {
      ASSERT_TRUE(d.channels()[ch].color.has_value()) << "channel " << ch;
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR((*d.channels()[ch].color)[k], c["colors"][ch][k].get<float>(), 1e-3);
      }
    }
  }

  // Voxels: the raw file holds (frame, channel, z, y, x) in C order.
  const std::vector<char> raw = readAll(dir_ / c["raw"].get<std::string>());
  ASSERT_EQ(raw.size(), d.byteSize());
  std::size_t offset = 0;
  for (std::size_t t = 0; t < d.frameCount(); ++t) {
    for (std::size_t ch = 0; ch < d.channelCount(); ++ch) {
      const Volume& v = d.volume(ch, t);
      EXPECT_EQ(std::memcmp(v.bytes().data(), raw.data() + offset, v.byteSize()), 0)
          << "voxels differ in channel " << ch << ", frame " << t;
      offset += v.byteSize();
    }
  }
}

// Streamed, with room for only two time points, every time point read alone
// holds the voxels the whole read does.
TEST_P(TiffFixtures, StreamedTimePointsHoldTheSameVoxels) {
  const nlohmann::json& c = find(GetParam());
  ASSERT_FALSE(c.is_null());
  ReadOptions options;
  options.streamFrames = true;
  options.frameBudget = 1;
  Dataset d = openDataset(dir_ / c["file"].get<std::string>(), options);
  const std::size_t frames = c["frames"].get<std::size_t>();
  ASSERT_EQ(d.frameCount(), frames);
  EXPECT_EQ(d.isStreamed(), frames > 1);
  EXPECT_EQ(d.reader(), c["reader"].get<std::string>());
  const std::vector<char> raw = readAll(dir_ / c["raw"].get<std::string>());
  ASSERT_EQ(raw.size(), d.byteSize());
  std::size_t offset = 0;
  for (std::size_t t = 0; t < frames; ++t) {
    d.showFrame(t, t + 1);
    for (std::size_t ch = 0; ch < d.channelCount(); ++ch) {
      const Volume& v = d.volume(ch, t);
      EXPECT_EQ(v.spacing(), d.spacing());
      EXPECT_EQ(std::memcmp(v.bytes().data(), raw.data() + offset, v.byteSize()), 0)
          << "voxels differ in channel " << ch << ", frame " << t;
      offset += v.byteSize();
    }
    if (d.isStreamed()) {
      EXPECT_LE(d.residentBytes(), 2 * d.byteSize() / frames);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(WrittenByTifffileAndTiffcp, TiffFixtures,
                         ::testing::Values("imagej_u8", "imagej_u16_time", "imagej_f32",
                                           "imagej_luts", "ome_u16", "ome_u8_tzc", "plain_u16_be",
                                           "tiled_f32_deflate", "rgb_contig", "rgb_planar",
                                           "with_previews", "plain_u16_lzw", "plain_u16_packbits",
                                           "plain_u16_deflate_tiled", "lsm", "imagej_contiguous",
                                           "planes", "planes_pattern"),
                         [](const auto& param) { return param.param; });

TEST_F(TiffFixtures, OneFilePerChannelCombinesIntoChannels) {
  const Dataset a = openDataset(dir_ / "imagej_u8.tif");
  const Dataset both = openChannels({dir_ / "imagej_u8.tif", dir_ / "imagej_u8.tif"});
  ASSERT_EQ(both.channelCount(), 6u);
  EXPECT_EQ(std::memcmp(both.volume(4).bytes().data(), a.volume(1).bytes().data(),
                        a.volume(1).byteSize()),
            0);
  EXPECT_THROW(openChannels({dir_ / "imagej_u8.tif", dir_ / "imagej_f32.tif"}), Error);
}

TEST_F(TiffFixtures, SpacingOverrideReplacesTheFileValues) {
  ReadOptions options;
  options.spacing = glm::dvec3(0.1, 0.2, 3.0);
  options.unit = "nm";
  const Dataset d = openDataset(dir_ / "imagej_u8.tif", options);
  EXPECT_EQ(d.spacing(), glm::dvec3(0.1, 0.2, 3.0));
  EXPECT_EQ(d.unit(), "nm");
  options.spacing = glm::dvec3(0.0, 1.0, 1.0);
  EXPECT_THROW(openDataset(dir_ / "imagej_u8.tif", options), Error);
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

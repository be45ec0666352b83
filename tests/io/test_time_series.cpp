// Time series from NRRD files with a time axis and from one file per time
// point named by a numbered range ("t{000..002}.tif").
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "core/Error.h"
#include "io/ImageJWriter.h"
#include "io/ReadOptions.h"
#include "io/ReaderRegistry.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

namespace fs = std::filesystem;

// A raw uchar NRRD: `header` lines after the magic, then `values` bytes.
void writeNrrd(const fs::path& file, const std::string& header,
               const std::vector<std::uint8_t>& values) {
  std::ofstream out(file, std::ios::binary);
  out << "NRRD0004\ntype: uchar\nencoding: raw\n" << header << "\n\n";
  out.write(reinterpret_cast<const char*>(values.data()),
            static_cast<std::streamsize>(values.size()));
}

// Value of voxel (x, y, z) of channel c at time t, as written below.
std::uint8_t value(std::size_t x, std::size_t y, std::size_t z, std::size_t c, std::size_t t) {
  return static_cast<std::uint8_t>(x + 4 * y + 16 * z + 50 * c + 100 * t);
}

TEST(TimeSeries, ANrrdTimeAxisBecomesTimePoints) {
  const fs::path dir = test::scratchDir("nrrd-time");
  // x 4, y 3, z 2, time 2: axis 0 fastest.
  std::vector<std::uint8_t> values;
  for (std::size_t t = 0; t < 2; ++t)
    for (std::size_t z = 0; z < 2; ++z)
      for (std::size_t y = 0; y < 3; ++y)
        for (std::size_t x = 0; x < 4; ++x)
          values.push_back(value(x, y, z, 0, t));
  writeNrrd(dir / "t.nrrd",
            "dimension: 4\nsizes: 4 3 2 2\nkinds: domain domain domain time\nspacings: 0.5 0.5 2 "
            "NaN",
            values);
  const Dataset d = openDataset(dir / "t.nrrd");
  ASSERT_EQ(d.frameCount(), 2u);
  ASSERT_EQ(d.channelCount(), 1u);
  EXPECT_EQ(d.extent(), (Extent{4, 3, 2}));
  EXPECT_DOUBLE_EQ(d.spacing().z, 2.0);
  for (std::size_t t = 0; t < 2; ++t) {
    const auto v = d.volume(0, t).voxels<std::uint8_t>();
    EXPECT_EQ(v[(1 * 3 + 2) * 4 + 3], value(3, 2, 1, 0, t));
  }
}

TEST(TimeSeries, ANrrdWithChannelsAndTimeReadsBoth) {
  const fs::path dir = test::scratchDir("nrrd-time-channels");
  // channel 2 (fastest, a vector axis), x 4, y 3, z 2, time 3.
  std::vector<std::uint8_t> values;
  for (std::size_t t = 0; t < 3; ++t)
    for (std::size_t z = 0; z < 2; ++z)
      for (std::size_t y = 0; y < 3; ++y)
        for (std::size_t x = 0; x < 4; ++x)
          for (std::size_t c = 0; c < 2; ++c)
            values.push_back(value(x, y, z, c, t % 2));
  writeNrrd(dir / "ct.nrrd",
            "dimension: 5\nsizes: 2 4 3 2 3\nkinds: vector domain domain domain time", values);
  const Dataset d = openDataset(dir / "ct.nrrd");
  ASSERT_EQ(d.frameCount(), 3u);
  ASSERT_EQ(d.channelCount(), 2u);
  EXPECT_EQ(d.volume(1, 2).voxels<std::uint8_t>()[(1 * 3 + 1) * 4 + 2], value(2, 1, 1, 1, 0));
  EXPECT_EQ(d.volume(0, 1).voxels<std::uint8_t>()[5], value(1, 1, 0, 0, 1));
  // Two time axes are refused, naming the file.
  writeNrrd(dir / "bad.nrrd",
            "dimension: 5\nsizes: 2 4 3 2 3\nkinds: time domain domain domain time", values);
  try {
    openDataset(dir / "bad.nrrd");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.nrrd"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("time"), std::string::npos) << e.what();
  }
}

Dataset oneTimePoint(std::size_t t) {
  Dataset d({ChannelInfo{"a", {}}, ChannelInfo{"b", {}}}, 1);
  for (std::size_t c = 0; c < 2; ++c) {
    Volume v = Volume::zeros(VoxelType::UInt8, {4, 3, 2});
    auto voxels = v.voxels<std::uint8_t>();
    for (std::size_t i = 0; i < voxels.size(); ++i)
      voxels[i] = static_cast<std::uint8_t>(i + 50 * c + 10 * t);
    v.setSpacing({1, 1, 3});
    d.setVolume(c, 0, std::move(v));
  }
  return d;
}

TEST(TimeSeries, OneFilePerTimePointByANumberedRange) {
  const fs::path dir = test::scratchDir("time-pattern");
  for (std::size_t t = 0; t < 3; ++t)
    writeImageJHyperstack(oneTimePoint(t), dir / ("t00" + std::to_string(t) + ".tif"));
  const auto files = timePointFiles(dir / "t{000..002}.tif");
  ASSERT_TRUE(files);
  ASSERT_EQ(files->size(), 3u);
  EXPECT_EQ(files->back().filename(), "t002.tif");
  const Dataset d = openDataset(dir / "t{000..002}.tif");
  ASSERT_EQ(d.frameCount(), 3u);
  ASSERT_EQ(d.channelCount(), 2u);
  for (std::size_t t = 0; t < 3; ++t)
    EXPECT_EQ(d.volume(1, t).voxels<std::uint8_t>()[5], 5 + 50 + 10 * t);
  EXPECT_EQ(d.reader(), "tiff/imagej+time");
  // A missing time point and a mismatched one are named.
  try {
    openDataset(dir / "t{000..003}.tif");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::NotFound);
    EXPECT_NE(std::string(e.what()).find("t003.tif"), std::string::npos) << e.what();
  }
  Dataset other({ChannelInfo{}}, 1);
  other.setVolume(0, 0, Volume::zeros(VoxelType::UInt8, {4, 3, 2}));
  writeImageJHyperstack(other, dir / "t003.tif");
  try {
    openDataset(dir / "t{000..003}.tif");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("t003.tif"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("every time point must match"), std::string::npos);
  }
  // Without leading zeros the numbers are not padded.
  EXPECT_EQ(timePointFiles(dir / "t{8..10}.tif")->front().filename(), "t8.tif");
  EXPECT_FALSE(timePointFiles(dir / "t{a..b}.tif"));
}

ReadOptions streamed(std::size_t budget = 1) {
  ReadOptions options;
  options.streamFrames = true;
  options.frameBudget = budget;
  return options;
}

TEST(TimeSeries, ARawNrrdStreamsItsTimePointsWithTheSameVoxels) {
  const fs::path dir = test::scratchDir("nrrd-time-streamed");
  // channel 2 (fastest), x 4, y 3, z 2, time 5; and the same as 16-bit
  // big-endian with one channel.
  std::vector<std::uint8_t> values, big;
  for (std::size_t t = 0; t < 5; ++t)
    for (std::size_t z = 0; z < 2; ++z)
      for (std::size_t y = 0; y < 3; ++y)
        for (std::size_t x = 0; x < 4; ++x) {
          for (std::size_t c = 0; c < 2; ++c)
            values.push_back(value(x, y, z, c, t % 2));
          const std::uint16_t v = static_cast<std::uint16_t>(value(x, y, z, 0, t) * 3 + 1000);
          big.push_back(static_cast<std::uint8_t>(v >> 8));
          big.push_back(static_cast<std::uint8_t>(v & 0xff));
        }
  writeNrrd(dir / "ct.nrrd",
            "dimension: 5\nsizes: 2 4 3 2 5\nkinds: vector domain domain domain time\n"
            "spacings: NaN 0.5 0.5 2 NaN",
            values);
  const Dataset whole = openDataset(dir / "ct.nrrd");
  Dataset d = openDataset(dir / "ct.nrrd", streamed());
  ASSERT_TRUE(d.isStreamed());
  ASSERT_EQ(d.frameCount(), 5u);
  ASSERT_EQ(d.channelCount(), 2u);
  EXPECT_DOUBLE_EQ(d.spacing().z, 2.0);
  for (std::size_t t = 0; t < 5; ++t) {
    d.showFrame(t, t + 1);
    for (std::size_t c = 0; c < 2; ++c) {
      const auto a = d.volume(c, t).voxels<std::uint8_t>();
      const auto b = whole.volume(c, t).voxels<std::uint8_t>();
      EXPECT_TRUE(std::equal(a.begin(), a.end(), b.begin())) << "channel " << c << ", t " << t;
      EXPECT_DOUBLE_EQ(d.volume(c, t).spacing().x, 0.5);
    }
  }
  {
    std::ofstream out(dir / "be.nrrd", std::ios::binary);
    out << "NRRD0004\ntype: ushort\nencoding: raw\nendian: big\ndimension: 4\n"
           "sizes: 4 3 2 5\nkinds: domain domain domain time\n\n";
    out.write(reinterpret_cast<const char*>(big.data()), static_cast<std::streamsize>(big.size()));
  }
  Dataset be = openDataset(dir / "be.nrrd", streamed());
  ASSERT_TRUE(be.isStreamed());
  be.showFrame(4);
  EXPECT_EQ(be.volume(0, 4).voxels<std::uint16_t>()[(1 * 3 + 2) * 4 + 3],
            value(3, 2, 1, 0, 4) * 3 + 1000);
  // Gzip data are read whole: a time point cannot be found without inflating
  // what comes before it.
  const std::string header =
      "NRRD0004\ntype: uchar\nencoding: gzip\ndimension: 4\n"
      "sizes: 4 3 2 5\nkinds: domain domain domain time\n\n";
  {
    std::ofstream(dir / "gz.nrrd", std::ios::binary) << header;
    std::ofstream(dir / "gz.raw", std::ios::binary) << std::string(4 * 3 * 2 * 5, '\x07');
  }
  ASSERT_EQ(std::system(("gzip -c '" + (dir / "gz.raw").string() + "' >> '" +
                         (dir / "gz.nrrd").string() + "'")
                            .c_str()),
            0);
  const Dataset gz = openDataset(dir / "gz.nrrd", streamed());
  EXPECT_FALSE(gz.isStreamed());
  EXPECT_EQ(gz.volume(0, 4).voxels<std::uint8_t>()[0], 7);
}

TEST(TimeSeries, ATimePointPatternStreamsOneFilePerTimePoint) {
  const fs::path dir = test::scratchDir("time-pattern-streamed");
  for (std::size_t t = 0; t < 4; ++t)
    writeImageJHyperstack(oneTimePoint(t), dir / ("t00" + std::to_string(t) + ".tif"));
  Dataset d = openDataset(dir / "t{000..003}.tif", streamed());
  ASSERT_TRUE(d.isStreamed());
  ASSERT_EQ(d.frameCount(), 4u);
  EXPECT_EQ(d.reader(), "tiff/imagej+time");
  for (std::size_t t = 0; t < 4; ++t) {
    d.showFrame(t, t + 1);
    EXPECT_EQ(d.volume(1, t).voxels<std::uint8_t>()[5], 5 + 50 + 10 * t);
    EXPECT_LE(d.residentBytes(), 2 * d.byteSize() / 4);
  }
  // A time point that does not match is named when it is shown.
  Dataset other({ChannelInfo{}, ChannelInfo{}}, 1);
  other.setVolume(0, 0, Volume::zeros(VoxelType::UInt8, {2, 3, 2}));
  other.setVolume(1, 0, Volume::zeros(VoxelType::UInt8, {2, 3, 2}));
  writeImageJHyperstack(other, dir / "t004.tif");
  Dataset bad = openDataset(dir / "t{000..004}.tif", streamed());
  try {
    bad.showFrame(4);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::Inconsistent);
    EXPECT_NE(std::string(e.what()).find("time point 5 differs"), std::string::npos) << e.what();
  }
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

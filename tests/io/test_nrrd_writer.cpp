// io/NrrdWriter.h: volumes written as NRRD and read back by the NRRD reader
// (teem), exactly.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/Error.h"
#include "io/NrrdWriter.h"
#include "io/ReaderRegistry.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

template <typename T>
Volume ramp(VoxelType type, Extent e) {
  Volume v = Volume::allocate(type, e);
  auto voxels = v.voxels<T>();
  for (std::size_t i = 0; i < voxels.size(); ++i)
    voxels[i] = static_cast<T>(static_cast<double>((i * 37) % 251) +
                               (type == VoxelType::Float32 ? 0.25 : 0.0));
  v.setSpacing({0.3, 0.45, 1.7});
  v.setUnit("µm");
  return v;
}

template <typename T>
void roundTrip(VoxelType type, const std::filesystem::path& file) {
  const Volume v = ramp<T>(type, {37, 23, 11});
  writeNrrd(v, file);
  const Dataset d = openDataset(file);
  EXPECT_EQ(d.reader(), "nrrd");
  ASSERT_EQ(d.extent(), v.extent());
  EXPECT_EQ(d.type(), type);
  EXPECT_EQ(d.spacing(), v.spacing());
  EXPECT_EQ(d.unit(), "µm");
  const auto a = v.voxels<T>(), b = d.volume(0).voxels<T>();
  EXPECT_TRUE(std::equal(a.begin(), a.end(), b.begin()));
}

TEST(NrrdWriter, EveryVoxelTypeReadsBackExactly) {
  const auto dir = test::scratchDir("nrrd-writer");
  roundTrip<std::uint8_t>(VoxelType::UInt8, dir / "u8.nrrd");
  roundTrip<std::uint16_t>(VoxelType::UInt16, dir / "u16.nrrd");
  roundTrip<float>(VoxelType::Float32, dir / "f32.nrrd");
  // A mask compresses: far fewer bytes than voxels.
  Volume zeros = Volume::zeros(VoxelType::UInt8, {256, 256, 64});
  writeNrrd(zeros, dir / "zeros.nrrd");
  EXPECT_LT(std::filesystem::file_size(dir / "zeros.nrrd"), zeros.byteSize() / 100);
}

TEST(NrrdWriter, AFailedWriteNamesTheFileAndLeavesNothing) {
  const auto dir = test::scratchDir("nrrd-writer-bad");
  const Volume v = ramp<std::uint8_t>(VoxelType::UInt8, {4, 4, 4});
  const auto target = dir / "no-such-folder" / "m.nrrd";
  try {
    writeNrrd(v, target);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.path(), target);
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "no-such-folder"));
  EXPECT_THROW(writeNrrd(Volume{}, dir / "empty.nrrd"), Error);
  EXPECT_TRUE(std::filesystem::is_empty(dir));
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

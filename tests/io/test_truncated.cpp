// Cut files (tests/fixtures/make_truncated.py): an Error(Truncated) naming
// the file and where it ends by default; with ReadOptions::salvage the
// leading complete time points, or z planes, and a note saying so.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>

#include "core/Error.h"
#include "io/ReaderRegistry.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

namespace fs = std::filesystem;

class Truncated : public ::testing::Test {
 public:
  static void SetUpTestSuite() {
    dir_ = test::pythonFixture("truncated", "tests/fixtures/make_truncated.py");
  }
  static fs::path dir_;

  // The error opening `name` gives, with `streamed` as `fluxel info` opens.
  static Error errorOf(const std::string& name, bool streamed) {
    ReadOptions options;
    options.streamFrames = streamed;
    try {
      openDataset(dir_ / name, options);
    } catch (const Error& e) {
      return e;
    }
    ADD_FAILURE() << name << " opened without an error";
    return Error(ErrorCode::InvalidArgument, "no error");
  }
  static Dataset salvaged(const std::string& name, bool streamed = false) {
    ReadOptions options;
    options.salvage = true;
    options.streamFrames = streamed;
    return openDataset(dir_ / name, options);
  }
};
fs::path Truncated::dir_;

// Pixel x of plane (t, z, c), as the fixture writes it.
std::uint16_t expected(std::size_t t, std::size_t z, std::size_t c, std::size_t x) {
  return static_cast<std::uint16_t>(((t * 4 + z) * 2 + c) * 100 + x);
}

// Every voxel of every channel and time point holds the fixture's value.
void expectPlanes(const Dataset& d) {
  for (std::size_t t = 0; t < d.frameCount(); ++t) {
    for (std::size_t c = 0; c < d.channelCount(); ++c) {
      const Volume& v = d.volume(c, t);
      const auto voxels = v.voxels<std::uint16_t>();
      const Extent e = v.extent();
      for (std::size_t z = 0; z < e.z; ++z) {
        for (std::size_t y = 0; y < e.y; y += 7) {
          for (std::size_t x = 0; x < e.x; x += 3) {
            ASSERT_EQ(voxels[(z * e.y + y) * e.x + x], expected(t, z, c, x))
                << "t " << t << " z " << z << " c " << c << " x " << x;
          }
        }
      }
    }
  }
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST_F(Truncated, ACutOmeTiffNamesItsLostDescriptionAndPages) {
  for (bool streamed : {false, true}) {
    const Error e = errorOf("ome_third.ome.tif", streamed);
    EXPECT_EQ(e.code(), ErrorCode::Truncated) << e.what();
    const std::string what = e.what();
    EXPECT_TRUE(contains(what, "ome_third.ome.tif")) << what;
    EXPECT_TRUE(contains(what, "the OME-XML description of page 1")) << what;
    EXPECT_TRUE(contains(what, "page 2 at offset")) << what;
    EXPECT_TRUE(contains(what, "lies past the end of the file (57583 bytes)")) << what;
  }
}

TEST_F(Truncated, ACutOmeTiffSalvagesItsFirstPageAsAPlainPlane) {
  const Dataset d = salvaged("ome_third.ome.tif", true);
  EXPECT_EQ(d.reader(), "tiff");
  EXPECT_EQ(d.extent(), (Extent{70, 50, 1}));
  EXPECT_EQ(d.channelCount(), 1u);
  expectPlanes(d);
  ASSERT_EQ(d.notes().size(), 1u);
  EXPECT_TRUE(contains(d.notes()[0], "salvaged: 1 plane, read as a plain stack")) << d.notes()[0];
  EXPECT_TRUE(contains(d.notes()[0], "OME-XML description")) << d.notes()[0];
}

TEST_F(Truncated, AnOmeTiffCutInsideAStripNamesThePage) {
  const Error e = errorOf("ome_strip.ome.tif", false);
  EXPECT_EQ(e.code(), ErrorCode::Truncated) << e.what();
  EXPECT_TRUE(contains(e.what(), "ome_strip.ome.tif")) << e.what();
  EXPECT_TRUE(contains(e.what(), "the pixel data of page 13 (strip 1 of 1, 7000 bytes at offset"))
      << e.what();
  EXPECT_TRUE(contains(e.what(), "runs past the end of the file (90476 bytes)")) << e.what();
}

TEST_F(Truncated, AnOmeTiffCutInsideAStripSalvagesItsCompleteTimePoints) {
  // Pages 1-12 are whole: time point 1 (8 planes) and half of time point 2.
  for (bool streamed : {false, true}) {
    const Dataset d = salvaged("ome_strip.ome.tif", streamed);
    EXPECT_EQ(d.reader(), "ome-tiff");
    EXPECT_EQ(d.extent(), (Extent{70, 50, 4}));
    EXPECT_EQ(d.channelCount(), 2u);
    EXPECT_EQ(d.frameCount(), 1u);
    EXPECT_FALSE(d.isStreamed());
    expectPlanes(d);
    ASSERT_EQ(d.notes().size(), 1u);
    EXPECT_TRUE(contains(d.notes()[0],
                         "salvaged: 8 of 24 planes (time point 1 of 3); the pixel "
                         "data of page 13"))
        << d.notes()[0];
  }
}

TEST_F(Truncated, ACutImageJHyperstackNamesThePagePastTheEnd) {
  for (const char* name : {"ij_third.tif", "ij_strip.tif"}) {
    const Error e = errorOf(name, true);
    EXPECT_EQ(e.code(), ErrorCode::Truncated) << e.what();
    EXPECT_TRUE(contains(e.what(), name)) << e.what();
    EXPECT_TRUE(contains(e.what(), "page 2 at offset 168384 lies past the end of the file"))
        << e.what();
  }
}

TEST_F(Truncated, ACutImageJHyperstackSalvagesTimePointsOrZPlanes) {
  const Dataset third = salvaged("ij_third.tif");
  EXPECT_EQ(third.reader(), "tiff/imagej");
  EXPECT_EQ(third.extent(), (Extent{70, 50, 4}));
  EXPECT_EQ(third.channelCount(), 2u);
  EXPECT_EQ(third.frameCount(), 1u);
  expectPlanes(third);
  ASSERT_EQ(third.notes().size(), 1u);
  EXPECT_TRUE(contains(third.notes()[0], "salvaged: 8 of 24 planes (time point 1 of 3)"))
      << third.notes()[0];

  // Cut inside plane 8: 7 whole planes, z 1-3 of both channels.
  const Dataset strip = salvaged("ij_strip.tif", true);
  EXPECT_EQ(strip.extent(), (Extent{70, 50, 3}));
  EXPECT_EQ(strip.channelCount(), 2u);
  EXPECT_EQ(strip.frameCount(), 1u);
  expectPlanes(strip);
  ASSERT_EQ(strip.notes().size(), 1u);
  EXPECT_TRUE(contains(strip.notes()[0],
                       "salvaged: 6 of 24 planes (z planes 1–3 of 4 of time point 1 of 3)"))
      << strip.notes()[0];
}

TEST_F(Truncated, ACutRawNrrdSalvagesTimePointsOrZPlanes) {
  const Error e = errorOf("third.nrrd", true);
  EXPECT_EQ(e.code(), ErrorCode::Truncated) << e.what();
  EXPECT_TRUE(contains(e.what(), "third.nrrd")) << e.what();
  EXPECT_TRUE(contains(e.what(), "holds 70000 bytes of data but the header declares 168000"))
      << e.what();

  const Dataset third = salvaged("third.nrrd", true);
  EXPECT_EQ(third.extent(), (Extent{70, 50, 4}));
  EXPECT_EQ(third.channelCount(), 2u);
  EXPECT_EQ(third.frameCount(), 1u);
  expectPlanes(third);
  ASSERT_EQ(third.notes().size(), 1u);
  EXPECT_TRUE(contains(third.notes()[0], "salvaged: 8 of 24 planes (time point 1 of 3)"))
      << third.notes()[0];

  const Dataset plane = salvaged("plane.nrrd");
  EXPECT_EQ(plane.extent(), (Extent{70, 50, 3}));
  EXPECT_EQ(plane.frameCount(), 1u);
  expectPlanes(plane);
  ASSERT_EQ(plane.notes().size(), 1u);
  EXPECT_TRUE(contains(plane.notes()[0], "z planes 1–3 of 4 of time point 1 of 3"))
      << plane.notes()[0];
}

TEST_F(Truncated, WholeFilesOpenAsBeforeWithoutANote) {
  for (const char* name :
       {"ome_whole.ome.tif", "ome_pages.ome.tif", "ij_whole.tif", "whole.nrrd"}) {
    for (bool salvage : {false, true}) {
      ReadOptions options;
      options.salvage = salvage;
      const Dataset d = openDataset(dir_ / name, options);
      EXPECT_EQ(d.extent(), (Extent{70, 50, 4})) << name;
      EXPECT_EQ(d.channelCount(), 2u) << name;
      EXPECT_EQ(d.frameCount(), 3u) << name;
      EXPECT_TRUE(d.notes().empty()) << name << ": " << d.notes().front();
      expectPlanes(d);
    }
  }
}

TEST_F(Truncated, MetadataPromisingMorePlanesThanPagesSaysHowManyAreMissing) {
  const fs::path bad = test::pythonFixture("bad-tiffs", "tests/fixtures/make_bad_tiffs.py");
  try {
    openDataset(bad / "imagej_lies.tif");
    FAIL() << "opened";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::Truncated) << e.what();
    EXPECT_TRUE(contains(e.what(),
                         "declares 1000 images but the file has 3 pages: 997 images "
                         "are missing"))
        << e.what();
  }
  try {
    openDataset(bad / "ome_lies.ome.tif");
    FAIL() << "opened";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::Truncated) << e.what();
    EXPECT_TRUE(contains(e.what(), "1999999998 planes are missing")) << e.what();
  }
  // Salvaged, the two pages there are are two z planes.
  ReadOptions options;
  options.salvage = true;
  const Dataset d = openDataset(bad / "ome_lies.ome.tif", options);
  EXPECT_EQ(d.extent(), (Extent{12, 16, 2}));
  ASSERT_EQ(d.notes().size(), 1u);
  EXPECT_TRUE(contains(d.notes()[0], "salvaged: 2 of 2000000000 planes (z planes 1–2 of "))
      << d.notes()[0];
}

// A TIFF cut inside its first directory, whose description declares no z
// planes (found by fuzzing: salvaging divided by the planes per time point).
TEST(TruncatedTiff, NothingToSalvageWhenNoPlanesAreDeclared) {
  const std::filesystem::path file =
      test::sourceDir() / "tests/fixtures/fuzz/tiff/salvage-no-planes-division";
  ReadOptions options;
  for (const bool salvage : {false, true}) {
    options.salvage = salvage;
    try {
      openDataset(file, options);
      FAIL() << "opened";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::Truncated) << e.what();
      EXPECT_EQ(e.path(), file);
      if (salvage) {
        EXPECT_TRUE(contains(e.what(), "nothing can be salvaged")) << e.what();
      }
    }
  }
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

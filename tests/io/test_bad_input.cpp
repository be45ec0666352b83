// Broken, lying and unsupported files give a typed error that names the file,
// never a crash and never an allocation of what a header claims.
#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <tuple>

#include "core/Error.h"
#include "io/ReaderRegistry.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

namespace fs = std::filesystem;

class BadTiff : public ::testing::TestWithParam<std::tuple<const char*, ErrorCode>> {
 public:
  static void SetUpTestSuite() {
    dir_ = test::pythonFixture("bad-tiffs", "tests/fixtures/make_bad_tiffs.py");
  }
  static fs::path dir_;
};
fs::path BadTiff::dir_;

TEST_P(BadTiff, GivesATypedErrorNamingTheFile) {
  const auto [name, expected] = GetParam();
  const fs::path file = dir_ / name;
  try {
    openDataset(file);
    FAIL() << name << " opened without an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), expected) << e.what();
    EXPECT_NE(std::string(e.what()).find(file.filename().string()), std::string::npos) << e.what();
    EXPECT_FALSE(e.reason().empty());
  }
}

INSTANTIATE_TEST_SUITE_P(
    Corpus, BadTiff,
    ::testing::Values(std::make_tuple("truncated_half.tif", ErrorCode::Truncated),
                      std::make_tuple("truncated_header.tif", ErrorCode::Unreadable),
                      std::make_tuple("imagej_lies.tif", ErrorCode::Truncated),
                      std::make_tuple("imagej_inconsistent.tif", ErrorCode::Inconsistent),
                      std::make_tuple("imagej_huge_contiguous.tif", ErrorCode::TooLarge),
                      std::make_tuple("ome_lies.ome.tif", ErrorCode::Truncated),
                      std::make_tuple("ome_garbage.ome.tif", ErrorCode::Corrupt),
                      std::make_tuple("int32.tif", ErrorCode::Unsupported),
                      std::make_tuple("float64.tif", ErrorCode::Unsupported),
                      std::make_tuple("bilevel.tif", ErrorCode::Unsupported),
                      std::make_tuple("mixed_pages.tif", ErrorCode::Inconsistent),
                      std::make_tuple("deflate_garbled.tif", ErrorCode::Corrupt),
                      std::make_tuple("absurd_size.tif", ErrorCode::TooLarge),
                      std::make_tuple("text.tif", ErrorCode::UnknownFormat),
                      std::make_tuple("empty.tif", ErrorCode::Truncated),
                      std::make_tuple("no_such_file.tif", ErrorCode::NotFound),
                      std::make_tuple("planes_mixed", ErrorCode::Inconsistent),
                      std::make_tuple("planes_channels_differ", ErrorCode::Inconsistent),
                      std::make_tuple("no_planes", ErrorCode::UnknownFormat),
                      std::make_tuple("no_planes/z*.tif", ErrorCode::NotFound)),
    [](const auto& param) {
      std::string n = std::get<0>(param.param);
      for (char& c : n) {
        if (!std::isalnum(static_cast<unsigned char>(c)))
          c = '_';
      }
      return n;
    });

TEST_F(BadTiff, MemoryLimitIsCheckedBeforeAllocating) {
  ReadOptions options;
  options.memoryLimit = 1000;  // good.tif holds 20 × 16 × 12 × 2 bytes
  try {
    openDataset(dir_ / "good.tif", options);
    FAIL() << "loaded past the memory limit";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::TooLarge) << e.what();
  }
  options.memoryLimit = 20 * 16 * 12 * 2;
  EXPECT_NO_THROW(openDataset(dir_ / "good.tif", options));
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

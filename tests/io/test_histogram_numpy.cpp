// The 1D and 2D histograms of files written by tifffile agree with numpy's
// numpy.histogram and numpy.histogram2d count for count: same edges, same
// gradient, same bin rule.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "io/FixtureManifest.h"
#include "io/ReaderRegistry.h"
#include "process/Histogram.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

class HistogramVersusNumpy : public ::testing::TestWithParam<std::string> {
 public:
  static void SetUpTestSuite() {
    fixtures_ =
        test::FixtureManifest::load("histogram", "tests/fixtures/make_histogram_fixtures.py");
    dir_ = fixtures_.dir;
  }

 protected:
  static const nlohmann::json& find(const std::string& name) { return fixtures_.find(name); }
  static test::FixtureManifest fixtures_;
  static std::filesystem::path dir_;
};

test::FixtureManifest HistogramVersusNumpy::fixtures_;
std::filesystem::path HistogramVersusNumpy::dir_;

TEST_P(HistogramVersusNumpy, CountsMatchExactly) {
  const nlohmann::json& c = find(GetParam());
  ASSERT_FALSE(c.is_null());
  ReadOptions read;
  read.spacing = glm::dvec3(c["spacing"][0].get<double>(), c["spacing"][1].get<double>(),
                            c["spacing"][2].get<double>());
  const Dataset d = openDataset(dir_ / c["file"].get<std::string>(), read);
  const Volume& v = d.volume(0);
  ASSERT_EQ(std::string(toString(v.type())), c["type"].get<std::string>());

  const Histogram1D h1 = histogram(v);
  EXPECT_EQ(h1.edges, c["edges"].get<std::vector<double>>());
  EXPECT_EQ(h1.counts, c["counts"].get<std::vector<std::uint64_t>>());
  EXPECT_EQ(h1.total(), v.voxelCount());

  const Histogram2D h2 = histogram2D(v);
  EXPECT_EQ(h2.intensityEdges, c["edges"].get<std::vector<double>>());
  EXPECT_EQ(h2.gradientFactor, c["factor"].get<double>());
  EXPECT_EQ(h2.total(), v.voxelCount());
  const auto joint = c["joint"].get<std::vector<std::vector<std::uint64_t>>>();
  ASSERT_EQ(joint.size(), kHistogramBins);
  std::size_t mismatches = 0;
  for (std::size_t i = 0; i < kHistogramBins; ++i) {
    for (std::size_t g = 0; g < kHistogramBins; ++g) {
      if (h2.at(i, g) != joint[i][g] && ++mismatches <= 5) {
        ADD_FAILURE() << "intensity bin " << i << ", gradient bin " << g << ": " << h2.at(i, g)
                      << " voxels, numpy counts " << joint[i][g];
      }
    }
  }
  EXPECT_EQ(mismatches, 0u);
}

INSTANTIATE_TEST_SUITE_P(Files, HistogramVersusNumpy,
                         ::testing::Values("u8", "u16", "f32", "u16_flat"));

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

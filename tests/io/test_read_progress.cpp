// Loading reports progress and can be stopped (the viewer's progress bar
// and Cancel button).
#include <gtest/gtest.h>

#include <vector>

#include "core/Error.h"
#include "io/ImageJWriter.h"
#include "io/ReaderRegistry.h"
#include "process/SampleGenerator.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

std::filesystem::path writeSample(const std::string& name) {
  SampleOptions o;
  o.size = {40, 36, 24};
  o.channels = 2;
  const auto path = test::scratchDir(name) / "s.tif";
  writeImageJHyperstack(generateSample(o), path);
  return path;
}

TEST(ReadProgress, FractionsGrowToOne) {
  const auto path = writeSample("read-progress");
  std::vector<double> seen;
  ReadOptions options;
  options.threads = 1;  // every plane reported by the one thread
  options.progress = [&](double f) {
    seen.push_back(f);
    return true;
  };
  const Dataset d = openDataset(path, options);
  EXPECT_EQ(d.channelCount(), 2u);
  ASSERT_EQ(seen.size(), 48u);  // 24 slices × 2 channels
  for (std::size_t i = 1; i < seen.size(); ++i)
    EXPECT_GT(seen[i], seen[i - 1]);
  EXPECT_DOUBLE_EQ(seen.back(), 1.0);
}

TEST(ReadProgress, ReturningFalseCancelsWithAClearError) {
  const auto path = writeSample("read-cancel");
  for (unsigned threads : {1u, 2u}) {
    int calls = 0;
    ReadOptions options;
    options.threads = threads;
    options.progress = [&](double) { return ++calls < 5; };
    try {
      openDataset(path, options);
      ADD_FAILURE() << "the read was not stopped";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::Cancelled);
      EXPECT_NE(std::string(e.what()).find("cancelled"), std::string::npos);
    }
    EXPECT_EQ(calls, 5);
  }
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

// Memory that a file claims but cannot have: refused before it is allocated,
// as an Error naming the file, the size asked and the budget; memory that
// runs out all the same is said in words, never as std::bad_alloc.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

#include "core/Error.h"
#include "core/LargeBuffer.h"
#include "core/ProcessInfo.h"
#include "io/MemoryBudget.h"
#include "io/ReaderRegistry.h"
#include "support/Sanitizers.h"
#include "support/TestSupport.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

namespace fs = std::filesystem;

bool underAddressSanitizer() {
#ifdef FLUXEL_ASAN
  return true;
#else
  return false;
#endif
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// Lowers RLIMIT_AS to what the process uses plus `headroom` while alive.
class AddressSpaceLimit {
 public:
  explicit AddressSpaceLimit(std::size_t headroom) {
    getrlimit(RLIMIT_AS, &saved_);
    rlimit lowered = saved_;
    lowered.rlim_cur = processStatusBytes("VmSize:") + headroom;
    setrlimit(RLIMIT_AS, &lowered);
  }
  ~AddressSpaceLimit() { setrlimit(RLIMIT_AS, &saved_); }
  AddressSpaceLimit(const AddressSpaceLimit&) = delete;
  AddressSpaceLimit& operator=(const AddressSpaceLimit&) = delete;

 private:
  rlimit saved_{};
};

class MemoryErrors : public ::testing::Test {
 public:
  static void SetUpTestSuite() {
    dir_ = test::pythonFixture("memory-errors", "tests/fixtures/make_memory_fixtures.py");
  }
  void TearDown() override { setDefaultMemoryLimit(0); }
  static fs::path dir_;
};
fs::path MemoryErrors::dir_;

TEST_F(MemoryErrors, DeflateDataClaimingMoreThanTheyCanHoldAreRefusedBeforeAllocating) {
  if (underAddressSanitizer())
    GTEST_SKIP() << "AddressSanitizer needs a huge address space";
  const fs::path file = dir_ / "deflate_tall.tif";
  // 16 GiB claimed; with 1 GiB of address space to spare, an allocation
  // would fail and the memory check would say TooLarge: Corrupt says the
  // claim was refused first.
  const AddressSpaceLimit limit(std::size_t{1} << 30);
  try {
    openDataset(file);
    FAIL() << "a page claiming 16 GiB from a few KiB opened";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_EQ(e.code(), ErrorCode::Corrupt) << message;
    EXPECT_TRUE(contains(message, "deflate_tall.tif")) << message;
    EXPECT_TRUE(contains(message, "page 1 claims 1.0 GiB")) << message;
    EXPECT_TRUE(contains(message, "64 × 8388648 pixels")) << message;
    EXPECT_TRUE(contains(message, "of deflate data, more than deflate can hold")) << message;
  }
}

// A folder of planes reads one sample of each page; a page of interleaved
// samples is staged a strip at a time. The staging is checked before it is
// allocated: here one row of the strip would take 2 GiB of a 16-byte strip.
TEST_F(MemoryErrors, AStripOfInterleavedSamplesIsCheckedBeforeItIsStaged) {
  if (underAddressSanitizer())
    GTEST_SKIP() << "AddressSanitizer needs a huge address space";
  const AddressSpaceLimit limit(std::size_t{1} << 30);
  try {
    openDataset(dir_ / "wide_planes");
    FAIL() << "a strip claiming 2 GiB from 16 bytes was read";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_EQ(e.code(), ErrorCode::Truncated) << message;
    EXPECT_TRUE(contains(message, "z000.tif")) << message;
    EXPECT_TRUE(contains(message, "strip 0 of page 1 needs 2.0 GiB")) << message;
    EXPECT_TRUE(contains(message, "past the end of the file")) << message;
  }
}

TEST_F(MemoryErrors, TheUndoctoredDeflateFileStillOpens) {
  const Dataset d = openDataset(dir_ / "deflate.tif");
  EXPECT_EQ(d.extent().x, 64u);
  EXPECT_EQ(d.extent().y, 64u);
  EXPECT_EQ(d.extent().z, 16u);
}

// Freed large buffers kept for reuse are resident beyond what the budget
// counts: a memory limit keeps them to an eighth of it.
TEST_F(MemoryErrors, TheMemoryLimitBoundsTheFreedBuffersKeptForReuse) {
  constexpr std::size_t MiB = std::size_t{1} << 20;
  auto freeOne = [&] {
    LargeBuffer b = allocateLarge(16 * MiB);
    std::fill_n(b.get(), 16 * MiB, std::byte{1});
  };
  setDefaultMemoryLimit(256 * MiB);  // an eighth: 32 MiB
  freeOne();
  freeOne();  // the same buffer again
  EXPECT_EQ(largeBufferStats().keptBytes, 16 * MiB);
  setDefaultMemoryLimit(64 * MiB);  // an eighth: 8 MiB, less than one
  EXPECT_EQ(largeBufferStats().keptBytes, 0u);
  freeOne();
  EXPECT_EQ(largeBufferStats().keptBytes, 0u);
  setDefaultMemoryLimit(0);  // the memory available: kLargeReserve
  freeOne();
  EXPECT_EQ(largeBufferStats().keptBytes, 16 * MiB);
  setLargeBufferReserve(0);
  setLargeBufferReserve(kLargeReserve);
}

TEST_F(MemoryErrors, AClaimAboveTheMemoryLimitNamesTheSizeAndTheBudget) {
  const fs::path file = dir_ / "small.tif";  // 7680 bytes of voxels
  ReadOptions options;
  options.memoryLimit = 4096;
  try {
    openDataset(file, options);
    FAIL() << "read past the memory limit";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_EQ(e.code(), ErrorCode::TooLarge) << message;
    EXPECT_TRUE(contains(message, "small.tif")) << message;
    EXPECT_TRUE(contains(message, "7.5 KiB")) << message;
    EXPECT_TRUE(contains(message, "4.0 KiB allowed by the memory limit")) << message;
  }
  // The process-wide limit (--memory-limit) where the options give none.
  setDefaultMemoryLimit(4096);
  EXPECT_THROW(openDataset(file), Error);
  setDefaultMemoryLimit(8192);
  EXPECT_EQ(openDataset(file).byteSize(), 7680u);
}

TEST_F(MemoryErrors, TheAvailableMemoryFollowsTheAddressSpaceLimit) {
  if (underAddressSanitizer())
    GTEST_SKIP() << "AddressSanitizer needs a huge address space";
  std::size_t available = 0;
  MemoryAvailable detail;
  {
    const AddressSpaceLimit limit(std::size_t{256} << 20);
    available = availableMemory();
    detail = memoryAvailable();
  }
  EXPECT_LE(available, std::size_t{256} << 20);
  EXPECT_GT(available, std::size_t{128} << 20);  // little is mapped in between
  EXPECT_TRUE(contains(detail.limitedBy, "ulimit -v")) << detail.limitedBy;
  EXPECT_GT(availableMemory(), std::size_t{256} << 20);
}

TEST_F(MemoryErrors, AnAllocationThatFailsIsTooLargeNamingTheFile) {
  if (underAddressSanitizer())
    GTEST_SKIP() << "AddressSanitizer aborts on an allocation it cannot make";
  const fs::path file = dir_ / "huge_claim.tif";  // 298 GiB claimed
  // Let the check pass; the allocation then fails (a limit of 8 GiB of
  // address space makes sure, whatever the computer's memory).
  ReadOptions options;
  options.memoryLimit = std::size_t{1} << 40;
  const AddressSpaceLimit limit(std::size_t{8} << 30);
  try {
    openDataset(file, options);
    FAIL() << "allocated 298 GiB";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_EQ(e.code(), ErrorCode::TooLarge) << message;
    EXPECT_TRUE(contains(message, "huge_claim.tif")) << message;
    EXPECT_TRUE(contains(message, "memory ran out")) << message;
    EXPECT_TRUE(contains(message, "298.0 GiB")) << message;
    EXPECT_TRUE(contains(message, "1.0 TiB allowed by the memory limit")) << message;
  }
}

// `fluxel ARGS` under `ulimit -v 3000000` (about 2.9 GiB of address space).
int runLimited(const std::string& args, std::string* output) {
  return test::runCommand(
      "sh -c " + test::shellQuote("ulimit -v 3000000; exec " +
                                  test::shellQuote(test::fluxelBinary()) + " " + args),
      output);
}

TEST_F(MemoryErrors, BenchLoadUnderAnAddressSpaceLimitSaysMemoryAndNamesTheFile) {
  if (underAddressSanitizer())
    GTEST_SKIP() << "AddressSanitizer needs a huge address space";
  ASSERT_TRUE(fs::exists(test::fluxelBinary()));
  std::string out;
  // About 3 GB claimed: more than the limit leaves.
  const std::string large = (dir_ / "large_claim.tif").string();
  EXPECT_NE(runLimited("bench load --runs 1 " + test::shellQuote(large), &out), 0);
  EXPECT_TRUE(contains(out, "large_claim.tif")) << out;
  EXPECT_TRUE(contains(out, "exceeds the memory available")) << out;
  EXPECT_TRUE(contains(out, "ulimit -v")) << out;
  EXPECT_FALSE(contains(out, "bad_alloc")) << out;

  // The doctored deflate file: its page, not the memory.
  const std::string tall = (dir_ / "deflate_tall.tif").string();
  EXPECT_NE(runLimited("bench load --runs 1 " + test::shellQuote(tall), &out), 0);
  EXPECT_TRUE(contains(out, "deflate_tall.tif: page 1 claims")) << out;
  EXPECT_FALSE(contains(out, "bad_alloc")) << out;

  // A limit set above what the process may have: the allocation fails, and
  // is said in words.
  const std::string huge = (dir_ / "huge_claim.tif").string();
  EXPECT_NE(runLimited("bench load --runs 1 --memory-limit 1T " + test::shellQuote(huge), &out), 0);
  EXPECT_TRUE(contains(out, "huge_claim.tif")) << out;
  EXPECT_TRUE(contains(out, "memory ran out")) << out;
  EXPECT_FALSE(contains(out, "bad_alloc")) << out;
}

TEST_F(MemoryErrors, MemoryLimitOptionRefusesAClaimAboveIt) {
  ASSERT_TRUE(fs::exists(test::fluxelBinary()));
  const std::string small = test::shellQuote((dir_ / "small.tif").string());
  std::string out;
  EXPECT_NE(test::runFluxel("info --memory-limit 4K " + small, test::emptyConfigDir(), &out), 0);
  EXPECT_TRUE(contains(out, "small.tif")) << out;
  EXPECT_TRUE(contains(out, "allowed by the memory limit")) << out;
  EXPECT_EQ(test::runFluxel("info --memory-limit 1M " + small, test::emptyConfigDir(), &out), 0)
      << out;
  EXPECT_NE(test::runFluxel("bench load --memory-limit 4K " + small, test::emptyConfigDir(), &out),
            0);
  EXPECT_TRUE(contains(out, "allowed by the memory limit")) << out;
  EXPECT_NE(test::runFluxel("info --memory-limit lots " + small, test::emptyConfigDir(), &out), 0);
  EXPECT_TRUE(contains(out, "--memory-limit")) << out;
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

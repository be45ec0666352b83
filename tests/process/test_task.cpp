// Progress and cancellation of the long-running algorithms, as the GUI's
// worker thread will use them.
#include "process/Task.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "process/AutoLevels.h"
#include "process/Gradient.h"
#include "process/Histogram.h"
#include "process/MedianFilter.h"

namespace fluxel {
namespace FLUXEL_UNITY_ID {  // this file's own (tests/CMakeLists.txt)

Volume ramp(VoxelType type, Extent e) {
  Volume v = Volume::allocate(type, e);
  visitVoxelType(type, [&](auto tag) {
    using T = decltype(tag);
    auto data = v.voxels<T>();
    for (std::size_t i = 0; i < data.size(); ++i)
      data[i] = static_cast<T>((i * 7919) % 251);
  });
  return v;
}

// Every algorithm, as a job on one volume with its result discarded.
struct Job {
  std::string name;
  std::function<void(const Volume&, TaskSpan)> run;
};

std::vector<Job> jobs() {
  return {
      {"median", [](const Volume& v, TaskSpan t) { medianFilter(v, {}, t); }},
      {"median 5",
       [](const Volume& v, TaskSpan t) {
         medianFilter(v, {2, {}, 2, {}}, t);
       }},
      {"gradient",
       [](const Volume& v, TaskSpan t) {
         gradientMagnitude(v, {true, 2}, t);
       }},
      {"histogram", [](const Volume& v, TaskSpan t) { histogram(v, 2, t); }},
      {"histogram2D", [](const Volume& v, TaskSpan t) { histogram2D(v, 2, t); }},
      {"valueRange", [](const Volume& v, TaskSpan t) { valueRange(v, 2, t); }},
      {"autoLevels",
       [](const Volume& v, TaskSpan t) {
         autoLevels(v, {3.0, 99.5, 2}, t);
       }},
  };
}

TEST(Task, ProgressGrowsAndEndsAtExactlyOne) {
  for (VoxelType type : {VoxelType::UInt8, VoxelType::UInt16, VoxelType::Float32}) {
    const Volume v = ramp(type, {300, 40, 30});
    for (const Job& job : jobs()) {
      SCOPED_TRACE(job.name + " " + std::string(toString(type)));
      std::vector<double> seen;
      std::mutex m;
      Task task([&](double f) {
        const std::lock_guard<std::mutex> lock(m);
        seen.push_back(f);
      });
      job.run(v, task);
      ASSERT_FALSE(seen.empty());
      EXPECT_GE(seen.size(), 3u) << "progress should move in steps, not only at the end";
      for (std::size_t i = 1; i < seen.size(); ++i)
        EXPECT_GT(seen[i], seen[i - 1]);
      EXPECT_EQ(seen.back(), 1.0);
      EXPECT_EQ(task.progress(), 1.0);
      EXPECT_LE(seen.size(), 1001u);
    }
  }
}

// Cancel from the progress callback, as a GUI's Cancel button would between
// two updates: the algorithm stops with Cancelled, well before the end, and
// the input is exactly as it was.
TEST(Task, CancelMidwayThrowsAndLeavesTheInputUnchanged) {
  for (VoxelType type : {VoxelType::UInt8, VoxelType::UInt16, VoxelType::Float32}) {
    const Volume v = ramp(type, {256, 64, 40});
    const Volume before = v.clone();
    for (const Job& job : jobs()) {
      SCOPED_TRACE(job.name + " " + std::string(toString(type)));
      std::atomic<double> last{0.0};
      Task* self = nullptr;
      Task task([&](double f) {
        last = f;
        if (f > 0.2)
          self->cancel();
      });
      self = &task;
      bool cancelled = false;
      try {
        job.run(v, task);
      } catch (const Cancelled& e) {
        cancelled = true;
        EXPECT_EQ(e.code(), ErrorCode::Cancelled);
      }
      EXPECT_TRUE(cancelled);
      EXPECT_TRUE(task.cancelled());
      EXPECT_LT(last.load(), 0.9) << "work went on after the cancel";
      EXPECT_EQ(std::memcmp(v.bytes().data(), before.bytes().data(), v.byteSize()), 0);
    }
  }
}

TEST(Task, CancelledBeforeStartDoesNoWork) {
  const Volume v = ramp(VoxelType::UInt8, {64, 64, 8});
  Task task;
  task.cancel();
  EXPECT_THROW(medianFilter(v, {}, task), Cancelled);
  EXPECT_EQ(task.progress(), 0.0);
}

TEST(Task, CancelHalfwayStopsADatasetFilter) {
  Dataset d({{"a", {}}, {"b", {}}}, 1);
  d.setVolume(0, 0, ramp(VoxelType::UInt16, {200, 100, 20}));
  d.setVolume(1, 0, ramp(VoxelType::UInt16, {200, 100, 20}));
  std::optional<Dataset> result;
  Task task([&](double f) {
    if (f >= 0.5)
      task.cancel();  // halfway: the first channel is done
  });
  EXPECT_THROW(result = medianFilter(d, MedianOptions{}, std::nullopt, task), Cancelled);
  EXPECT_FALSE(result.has_value());
  EXPECT_LT(task.progress(), 0.9);
}

// The GUI's way: the job runs on a worker thread, Cancel comes from another.
TEST(Task, CancelFromAnotherThreadStopsTheWorker) {
  const Volume v = ramp(VoxelType::UInt8, {512, 256, 64});
  Task task;
  std::atomic<bool> cancelled{false}, finished{false};
  std::thread worker([&] {
    try {
      medianFilter(v, MedianOptions{2, {}, 0, {}}, task);  // 5×5×5: about a second
      finished = true;
    } catch (const Cancelled&) {
      cancelled = true;
    }
  });
  while (task.progress() == 0.0)
    std::this_thread::yield();
  task.cancel();
  worker.join();
  EXPECT_TRUE(cancelled);
  EXPECT_FALSE(finished);
  EXPECT_LT(task.progress(), 1.0);
}

TEST(TaskSpan, PartsMapIntoTheParentAndReachItsEnd) {
  std::vector<double> seen;
  Task task([&](double f) { seen.push_back(f); });
  TaskSpan whole = task;
  const TaskSpan second = whole.part(0.5, 1.0);
  const TaskSpan quarter = second.part(0.0, 0.5);
  quarter.report(0.5);
  EXPECT_DOUBLE_EQ(task.progress(), 0.625);
  quarter.report(1.0);
  EXPECT_DOUBLE_EQ(task.progress(), 0.75);
  second.report(0.1);  // less than seen: ignored
  EXPECT_DOUBLE_EQ(task.progress(), 0.75);
  second.report(1.0);
  EXPECT_EQ(task.progress(), 1.0);
  EXPECT_EQ(seen.back(), 1.0);
  // A span of no task does nothing.
  const TaskSpan none;
  none.report(1.0);
  EXPECT_FALSE(none.cancelled());
}

}  // namespace FLUXEL_UNITY_ID
}  // namespace fluxel

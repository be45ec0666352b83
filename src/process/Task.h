#pragma once

#include <atomic>
#include <cstddef>
#include <functional>
#include <mutex>

#include "core/Error.h"

namespace fluxel {

// Thrown by an algorithm whose task was cancelled. Algorithms never change
// their input and build their result aside, so when this arrives there is no
// result and nothing the caller can see has changed.
class Cancelled : public Error {
 public:
  Cancelled() : Error(ErrorCode::Cancelled, "cancelled") {}
};

// The caller's handle on one long computation (a filter, a histogram): a
// cancellation flag and a progress callback. The GUI creates one per job,
// runs the algorithm on a worker thread and calls cancel() from the UI thread.
//
// The callback runs on whichever algorithm thread finished a step, never on
// two threads at once, with fractions that only grow, at most about a
// thousand times per task, and once with exactly 1.0 when the work completes.
// It may call cancel(); it must not start other work on this task.
class Task {
 public:
  using ProgressCallback = std::function<void(double fraction)>;

  Task() = default;
  explicit Task(ProgressCallback onProgress) : onProgress_(std::move(onProgress)) {}
  Task(const Task&) = delete;
  Task& operator=(const Task&) = delete;

  // From any thread: the running algorithm stops at its next step and throws
  // Cancelled.
  void cancel() noexcept { cancelled_.store(true, std::memory_order_relaxed); }
  bool cancelled() const noexcept { return cancelled_.load(std::memory_order_relaxed); }
  // Fraction done in [0, 1], from any thread.
  double progress() const noexcept { return progress_.load(std::memory_order_relaxed); }

  // For algorithms (through TaskSpan): records `fraction` of the whole task as
  // done; smaller values than already reported are ignored.
  void report(double fraction);

 private:
  std::atomic<bool> cancelled_{false};
  std::atomic<double> progress_{0.0};
  std::mutex callbackMutex_;
  double lastCallback_ = -1.0;  // guarded by callbackMutex_
  ProgressCallback onProgress_;
};

// The share of a task's progress that one algorithm call covers, so that an
// algorithm built of others (a histogram that first scans the value range, a
// dataset filtered channel by channel) hands each part its own slice of
// [0, 1]. Cheap to copy; a default one belongs to no task: never cancelled,
// reports nowhere. A Task converts to the span of all of it.
class TaskSpan {
 public:
  TaskSpan() = default;
  TaskSpan(Task& task) : task_(&task) {}  // NOLINT(google-explicit-constructor): pass a Task as is

  // The sub-span [from, to] of this span, both fractions of it.
  TaskSpan part(double from, double to) const;
  bool cancelled() const { return task_ != nullptr && task_->cancelled(); }
  void throwIfCancelled() const {
    if (cancelled())
      throw Cancelled();
  }
  // Records `fraction` of this span as done.
  void report(double fraction) const;

 private:
  Task* task_ = nullptr;
  double begin_ = 0.0, end_ = 1.0;
};

// Counts the steps of one parallel loop, from any of its threads: begin()
// before a step throws Cancelled once the task is cancelled, and finish()
// after it reports the fraction of steps done.
class TaskSteps {
 public:
  TaskSteps(TaskSpan span, std::size_t total) : span_(span), total_(total) {}

  void begin() const { span_.throwIfCancelled(); }
  void finish(std::size_t steps = 1);

 private:
  TaskSpan span_;
  std::size_t total_;
  std::atomic<std::size_t> done_{0};
};

}  // namespace fluxel

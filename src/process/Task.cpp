#include "process/Task.h"

#include <algorithm>

namespace fluxel {

namespace {

// The callback runs when progress grew by at least this much (or reached
// 1.0): enough for a smooth progress bar, few enough that the lock it takes
// never slows the workers down.
constexpr double kCallbackStep = 1.0 / 1000.0;

}  // namespace

void Task::report(double fraction) {
  fraction = std::clamp(fraction, 0.0, 1.0);
  double seen = progress_.load(std::memory_order_relaxed);
  while (fraction > seen &&
         !progress_.compare_exchange_weak(seen, fraction, std::memory_order_relaxed)) {
  }
  if (!onProgress_)
    return;
  const std::lock_guard<std::mutex> lock(callbackMutex_);
  // Re-read under the lock: another thread may have reported more meanwhile,
  // and the callback must only ever see growing values.
  const double now = progress_.load(std::memory_order_relaxed);
  const bool complete = now >= 1.0 && lastCallback_ < 1.0;
  if (complete || now >= lastCallback_ + kCallbackStep) {
    lastCallback_ = now;
    onProgress_(now);
  }
}

TaskSpan TaskSpan::part(double from, double to) const {
  TaskSpan sub = *this;
  const double width = end_ - begin_;
  sub.begin_ = from <= 0.0 ? begin_ : begin_ + width * from;
  // Exactly end_ for to == 1, so that the last part of a task reaches 1.0.
  sub.end_ = to >= 1.0 ? end_ : begin_ + width * to;
  return sub;
}

void TaskSpan::report(double fraction) const {
  if (task_ == nullptr)
    return;
  task_->report(fraction >= 1.0 ? end_ : begin_ + (end_ - begin_) * std::max(fraction, 0.0));
}

void TaskSteps::finish(std::size_t steps) {
  const std::size_t done = done_.fetch_add(steps, std::memory_order_relaxed) + steps;
  span_.report(done >= total_ ? 1.0 : static_cast<double>(done) / static_cast<double>(total_));
}

}  // namespace fluxel

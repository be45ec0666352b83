#include "core/FrameStream.h"

#include <utility>

namespace fluxel {

FrameLoader::FrameLoader(std::shared_ptr<const FrameSource> source)
    : source_(std::move(source)), thread_([this] { run(); }) {}

FrameLoader::~FrameLoader() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  thread_.join();
}

void FrameLoader::run() {
  std::unique_lock lock(mutex_);
  for (;;) {
    changed_.wait(lock, [&] { return stop_ || wanted_.has_value(); });
    if (stop_)
      return;
    const std::size_t frame = *wanted_;
    wanted_.reset();
    reading_ = frame;
    ready_.reset();
    result_.clear();
    error_ = nullptr;
    lock.unlock();
    std::vector<Volume> volumes;
    std::exception_ptr error;
    try {
      volumes = source_->readFrame(frame);
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    reading_.reset();
    ++reads_;
    // A newer wish replaces what was read ahead; a taker waiting for this
    // time point has asked for it again, so it is kept for them.
    if (!wanted_ || *wanted_ == frame) {
      if (wanted_)
        wanted_.reset();
      ready_ = frame;
      result_ = std::move(volumes);
      error_ = error;
    }
    changed_.notify_all();
  }
}

std::vector<Volume> FrameLoader::take(std::size_t frame) {
  std::unique_lock lock(mutex_);
  const bool coming = ready_ == frame || reading_ == frame || wanted_ == frame;
  if (!coming) {
    ready_.reset();
    result_.clear();
    wanted_ = frame;
    changed_.notify_all();
  } else if (reading_ == frame) {
    wanted_ = frame;  // keep it when it lands, whatever was asked meanwhile
  }
  changed_.wait(lock, [&] { return ready_ == frame && !reading_ && !wanted_; });
  ready_.reset();
  std::vector<Volume> volumes = std::move(result_);
  result_.clear();
  if (std::exception_ptr error = std::exchange(error_, nullptr))
    std::rethrow_exception(error);
  return volumes;
}

void FrameLoader::prefetch(std::size_t frame) {
  std::lock_guard lock(mutex_);
  if (ready_ == frame || reading_ == frame || wanted_ == frame)
    return;
  if (ready_) {
    ready_.reset();
    result_.clear();
    error_ = nullptr;
  }
  wanted_ = frame;
  changed_.notify_all();
}

std::optional<std::size_t> FrameLoader::pending() const {
  std::lock_guard lock(mutex_);
  if (wanted_)
    return wanted_;
  if (reading_)
    return reading_;
  return ready_;
}

std::size_t FrameLoader::reads() const {
  std::lock_guard lock(mutex_);
  return reads_;
}

}  // namespace fluxel

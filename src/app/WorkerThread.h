#pragma once

// A thread whose results the UI thread takes over (not part of the app's
// API).
#include <atomic>
#include <cstdint>

#include <QThread>

namespace fluxel::app {

// Qt orders what a worker thread wrote before what the UI thread reads
// after the worker's finished() signal, a queued call or QThread::wait(),
// but it does so with its own futex-based locks, which ThreadSanitizer does
// not see: voxels a reader wrote and a histogram later counts then look
// like a race. Every such handoff also passes through one counter, released
// by the sender after it wrote and acquired by the receiver before it
// reads. One atomic operation a handoff, and the order Qt already gives is
// one the sanitizer sees too.
class WorkerThread : public QThread {
 public:
  // On the sending thread, after writing what the receiver will read.
  static void sent() { counter().fetch_add(1, std::memory_order_release); }
  // On the receiving thread, first in a slot connected to finished() or a
  // queued call, before reading what the sender wrote.
  static void received() { (void)counter().load(std::memory_order_acquire); }
  // QThread::wait(), then what the thread wrote is the caller's to read.
  void join() {
    wait();
    received();
  }

 protected:
  virtual void work() = 0;

 private:
  void run() final {
    work();
    sent();
  }
  static std::atomic<std::uint64_t>& counter() {
    static std::atomic<std::uint64_t> handoffs{0};
    return handoffs;
  }
};

}  // namespace fluxel::app

// A live viewer's copy of the pipeline topics, handed over off the control path.
//
// Inputs:  each sample an Output<Msg> of a ViewPath::Tap topic publishes (offer(), on the
//          component's thread).
// Outputs: the newest of them, at most `rate` times a second (Hz, bridge.rate), written on the
//          process's one tap thread by a best-effort writer of the same topic in the DDS partition
//          kViewPartition, which only a viewer (`facetrack bridge`, ReaderRole::View) reads.
//
// Why: a viewer that read the 30 Hz topics itself would be one more reader that every writer
// delivers to, and wakes, on the control path, for every sample (capture -> TrackingCommand p99
// 1.5-2x on 2 cores, docs/performance.md). Here the writer's thread only copies the sample into a
// slot, and never waits for it: when the tap thread holds the slot, the copy is skipped (the
// viewer gets the next one). The tap thread runs as SCHED_IDLE, so anything of the robot's
// preempts it at once.
#pragma once

#include <chrono>
#include <mutex>

#include "facetrack/runtime/dds.h"

namespace facetrack::runtime {

class ViewTap {
 public:
  class Entry {
   public:
    virtual ~Entry() = default;
    // On the tap thread: writes the slot's sample if a new one came since the last call.
    virtual void flush() = 0;
  };
  // The process's taps share one thread, started with the first entry and stopped with the last;
  // it flushes every entry each 1/rate s (the highest rate of those added).
  static void add(Entry* e, double rate);
  // Returns once the thread no longer uses `e`.
  static void remove(Entry* e);
};

template <class Msg>
class ViewSlot final : public ViewTap::Entry {
 public:
  ViewSlot(Participant& p, double rate) : writer_(p, "", WriterRole::View) { ViewTap::add(this, rate); }
  ~ViewSlot() override { ViewTap::remove(this); }
  ViewSlot(const ViewSlot&) = delete;
  ViewSlot& operator=(const ViewSlot&) = delete;

  // On the writer's thread: never blocks, never allocates (a pipeline sample has a fixed size).
  void offer(const Msg& s) {
    std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
    if (!lock.owns_lock()) return;  // the tap is copying the one before: the viewer gets the next
    slot_ = s;
    fresh_ = true;
  }

  // Blocks until `count` viewers' readers match the tap, or the timeout; true when they do.
  bool wait_for_viewers(int count, std::chrono::milliseconds timeout) {
    return writer_.wait_for_readers(count, timeout);
  }

  void flush() override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!fresh_) return;
      out_ = slot_;
      fresh_ = false;
    }
    writer_.write(out_);
  }

 private:
  Writer<Msg> writer_;
  std::mutex mutex_;
  Msg slot_{};
  bool fresh_ = false;
  Msg out_{};  // the tap thread's own copy: written outside the lock
};

}  // namespace facetrack::runtime

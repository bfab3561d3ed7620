// A component's typed ports, declared from the topic table (topics.h) and owned by the Component
// base class, which tears them down in a safe order.
//
// Output<Msg>: publish() writes the sample, records it in <run_dir>/<topic>.csv and counts it, in
//              one call, and offers it to the live viewer's tap (view_tap.h); resend() writes the
//              last sample again (lockstep asks), unrecorded.
// Input<Msg, N>: the DDS listener pushes each sample into a guarded queue of N and wakes the
//              loop; the loop pops. The reader is destroyed before its queue. In real time it
//              also logs when each sample arrived, to
//              <run_dir>/received_<topic>_by_<component>.csv (seq, stamp_ns, received_ns on the
//              system clock): with the writer's CSV, the latency of every hop.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

#include "facetrack/runtime/dds.h"
#include "facetrack/runtime/inbox.h"
#include "facetrack/runtime/recorder.h"
#include "facetrack/runtime/view_tap.h"

namespace facetrack::runtime {

class Port {
 public:
  virtual ~Port() = default;
};

template <class Msg>
class Output : public Port {
 public:
  // `published` (may be null) counts the samples; the CSV is <run_dir>/<file_stem>.csv.
  // `view_rate` > 0 (Hz): a ViewPath::Tap topic's samples also go to a live viewer's tap.
  Output(Participant& p, const std::string& run_dir, const RecordOptions& record, std::atomic<std::uint64_t>* published,
         double view_rate = 0.0, const std::string& file_stem = Topic<Msg>::spec.suffix)
      : writer_(p), csv_(run_dir, record, file_stem), published_(published) {
    if constexpr (kTapped) {
      if (view_rate <= 0.0) return;
      try {
        view_ = std::make_unique<ViewSlot<Msg>>(p, view_rate);
      } catch (const DdsError& e) {
        // A viewer's copy is never worth the component: it goes on without (view_error()). With
        // dds.secure, permissions made before the taps existed refuse the tap's partition.
        view_error_ = e.what();
      }
    }
  }
  // Why this output has no tap though it was given a rate, or "".
  const std::string& view_error() const { return view_error_; }

  void publish(const Msg& s) {
    writer_.write(s);
    if constexpr (kTapped)
      if (view_) view_->offer(s);  // after the write: the pipeline's reader first
    csv_.write(s);
    last_ = s;
    any_ = true;
    if (published_ != nullptr) ++*published_;
  }
  void resend() {
    if (any_) writer_.write(last_);
  }
  // Blocks until `count` live viewers read this output's tap, or the timeout; false without a tap.
  bool wait_for_viewers(int count, std::chrono::milliseconds timeout) {
    if constexpr (kTapped)
      if (view_) return view_->wait_for_viewers(count, timeout);
    return false;
  }
  // Whether the last sample published answers input `seq` (lockstep: re-send it, do not recompute).
  bool answered(std::uint32_t seq) const { return any_ && last_.seq() == seq; }
  const Msg& last() const { return last_; }

 private:
  Writer<Msg> writer_;
  static constexpr bool kTapped = Topic<Msg>::spec.view == ViewPath::Tap;
  std::unique_ptr<ViewSlot<Msg>> view_;
  std::string view_error_;
  CsvRecorder<Msg> csv_;
  std::atomic<std::uint64_t>* published_;
  Msg last_{};
  bool any_ = false;
};

template <class Msg, std::size_t N = 64>
class Input : public Port {
 public:
  // `receive_log_dir` empty: no receive log (lockstep, or no run folder).
  Input(Participant& p, Wakeup& wakeup, ReaderRole role = ReaderRole::Component,
        const std::string& receive_log_dir = "", const std::string& component = "", const RecordOptions& record = {})
      : queue_(wakeup),
        received_(receive_log_dir, std::string("received_") + Topic<Msg>::spec.suffix + "_by_" + component,
                  "seq,stamp_ns,received_ns\n", record),
        reader_(
            p,
            [this](const Msg& s) {
              log_arrival(s);
              queue_.push(s);
            },
            role) {}
  bool pop(Msg& out) { return queue_.pop(out); }
  bool pop_latest(Msg& out) { return queue_.pop_latest(out); }
  // The writers matched now (the DDS subscription-matched status), dead processes' included.
  int matched_writers() const { return reader_.matched_writers(); }
  std::uint64_t writers_generation() const { return reader_.writers_generation(); }
  // Those of them that are alive, named. Allocates: call it only when matched_writers() > 1.
  std::vector<WriterSeen> live_writers() const { return reader_.live_writers(); }
  const std::string& topic() const { return reader_.topic(); }

 private:
  // On the listener thread, the only one that writes the log; the row's buffer is reserved.
  void log_arrival(const Msg& s) {
    if (!received_.open()) return;
    const auto now =
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
            .count();
    char text[80];
    std::snprintf(text, sizeof text, "%u,%lld,%lld\n", static_cast<unsigned>(s.seq()),
                  static_cast<long long>(s.stamp_ns()), static_cast<long long>(now));
    received_.row() += text;
    received_.end_row();
  }

  GuardedQueue<Msg, N> queue_;  // declared first: it outlives the reader that pushes into it
  CsvFile received_;
  Reader<Msg> reader_;
};

}  // namespace facetrack::runtime

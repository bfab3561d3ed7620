// A component's typed ports, declared from the topic table (topics.h) and owned by the Component
// base class, which tears them down in a safe order.
//
// Output<Msg>: publish() writes the sample, records it in <run_dir>/<topic>.csv and counts it, in
//              one call; resend() writes the last sample again (lockstep asks), unrecorded.
// Input<Msg, N>: the DDS listener pushes each sample into a guarded queue of N and wakes the
//              loop; the loop pops. The reader is destroyed before its queue.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "facetrack/runtime/dds.h"
#include "facetrack/runtime/inbox.h"
#include "facetrack/runtime/recorder.h"

namespace facetrack::runtime {

class Port {
 public:
  virtual ~Port() = default;
};

template <class Msg>
class Output : public Port {
 public:
  // `published` (may be null) counts the samples; the CSV is <run_dir>/<file_stem>.csv.
  Output(Participant& p, const std::string& run_dir, const RecordOptions& record, std::atomic<std::uint64_t>* published,
         const std::string& file_stem = Topic<Msg>::spec.suffix)
      : writer_(p), csv_(run_dir, record, file_stem), published_(published) {}

  void publish(const Msg& s) {
    writer_.write(s);
    csv_.write(s);
    last_ = s;
    any_ = true;
    if (published_ != nullptr) ++*published_;
  }
  void resend() {
    if (any_) writer_.write(last_);
  }
  // Whether the last sample published answers input `seq` (lockstep: re-send it, do not recompute).
  bool answered(std::uint32_t seq) const { return any_ && last_.seq() == seq; }
  const Msg& last() const { return last_; }

 private:
  Writer<Msg> writer_;
  CsvRecorder<Msg> csv_;
  std::atomic<std::uint64_t>* published_;
  Msg last_{};
  bool any_ = false;
};

template <class Msg, std::size_t N = 64>
class Input : public Port {
 public:
  Input(Participant& p, Wakeup& wakeup, ReaderRole role = ReaderRole::Component)
      : queue_(wakeup),
        reader_(
            p, [this](const Msg& s) { queue_.push(s); }, role) {}
  bool pop(Msg& out) { return queue_.pop(out); }
  bool pop_latest(Msg& out) { return queue_.pop_latest(out); }
  // The writers matched now (the DDS subscription-matched status), dead processes' included.
  int matched_writers() const { return reader_.matched_writers(); }
  std::uint64_t writers_generation() const { return reader_.writers_generation(); }
  // Those of them that are alive, named. Allocates: call it only when matched_writers() > 1.
  std::vector<PeerWriter> live_writers() const { return reader_.live_writers(); }
  const std::string& topic() const { return reader_.topic(); }

 private:
  GuardedQueue<Msg, N> queue_;  // declared first: it outlives the reader that pushes into it
  Reader<Msg> reader_;
};

}  // namespace facetrack::runtime

// What every component shares: its own DomainParticipant, its logger, one loop thread that no
// exception escapes, its typed ports (owned here and torn down after the thread has stopped), a
// ComponentStatus writer, the run's clock settings, and the lockstep protocol of a pipeline stage.
// Components are created with make_component(), whose owner stops and joins the loop thread
// before any part of the component is destroyed.
//
// Inputs:  RunContext (DDS settings, run folder, clock mode, camera period and frame count).
// Outputs: ComponentStatus at 1 Hz and on every state change; <run_dir>/component_status_<name>.csv;
//          under `launch`, a heartbeat on every turn of the loop (heartbeat.h), so a loop that
//          stops turning is seen by the supervisor.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <vector>

#include "facetrack/runtime/dds.h"
#include "facetrack/runtime/heartbeat.h"
#include "facetrack/runtime/inbox.h"
#include "facetrack/runtime/log.h"
#include "facetrack/runtime/ports.h"
#include "facetrack/runtime/recorder.h"
#include "facetrack/runtime/topics.h"

namespace facetrack::runtime {

enum class ClockMode { Lockstep, Realtime };

struct RunContext {
  DdsSettings dds;
  std::string run_dir;  // CSV output folder; empty records nothing
  ClockMode clock = ClockMode::Realtime;
  std::int64_t period_ns = 33333333;  // camera period: the lockstep step
  std::uint32_t frames = 900;         // frames in a run (duration / period)
  double stall_timeout = 10.0;        // s of wall time without input before a lockstep run gives up
  // Lockstep never waits on one lost sample: the driver re-sends the RobotState it waits on after
  // this long, and every stage answers an input it has already answered by re-sending its output.
  // Resends are not recorded, so the logged run is unchanged. (Fast DDS 2.9 can lose a reliable
  // transient-local sample to a late-joining reader: eProsima/Fast-DDS#3822.)
  double lockstep_resend = 0.25;  // s of wall time
  // Real time: when the run began, ns on the system clock, shared by every process of a
  // deployment (0 until the runner sets it); the sim person moves on this clock.
  std::int64_t start_ns = 0;
  RecordOptions record;  // how the CSV files are written
  // Hz: how often each output of a ViewPath::Tap topic hands a live viewer its newest sample
  // (bridge.rate; view_tap.h); 0: no taps.
  double view_rate = 0.0;
  // Lockstep also picks the pipeline topics' durability (TopicKind).
  bool lockstep() const { return clock == ClockMode::Lockstep; }
  std::int64_t stamp_of(std::uint32_t seq) const { return static_cast<std::int64_t>(seq) * period_ns; }
};

// Nanoseconds on the system clock: the real-time clock every process agrees on.
std::int64_t system_now_ns();

class Component {
 public:
  Component(const std::string& name, const RunContext& ctx);
  // The owner (ComponentPtr) has already stopped and joined the thread.
  virtual ~Component();
  Component(const Component&) = delete;
  Component& operator=(const Component&) = delete;

  // Starts the loop thread. `finished` (optional) is notified when the thread ends.
  void start(Wakeup* finished = nullptr);
  void request_stop();
  void join();

  bool finished() const { return finished_.load(); }
  bool failed() const { return state_.load() == msg::COMPONENT_FAULT; }
  msg::ComponentState state() const { return static_cast<msg::ComponentState>(state_.load()); }
  const std::string& name() const { return name_; }
  std::string last_error() const;

  // A window (--view). GUI toolkits such as Qt must be driven from the main thread, so the
  // runner calls pump_gui() there, at least every gui_period while the run lasts, and close_gui()
  // once after the thread has ended. Components without a window do nothing.
  virtual bool has_gui() const { return false; }
  virtual void pump_gui() {}
  virtual void close_gui() {}
  static constexpr std::chrono::milliseconds gui_period{15};

 protected:
  // The loop: returns when the run is complete or stopping() is true. May throw; the thread
  // catches everything, logs it and reports COMPONENT_FAULT.
  virtual void run() = 0;
  // Called on the loop thread after run() ends, however it ends: leave hardware safe here.
  virtual void on_exit() {}

  bool stopping() const { return stop_.load(); }
  // Waits for input or the timeout; true while the component should keep going. Each call is a
  // heartbeat: a loop must call it (or idle()) at least every few tens of ms.
  bool wait_for_input(std::chrono::nanoseconds timeout);
  // A sign of life without a wait, for a loop turn that does not wait.
  void beat() {
    if (beat_ != nullptr) beat_->store(monotonic_now_ns(), std::memory_order_relaxed);
  }
  // Before a call that may block for up to `pause` on purpose (opening a device that is slow to
  // answer): the heartbeat counts as given until then, so the supervisor does not take the wait
  // for a hang.
  void beat_ahead(std::chrono::nanoseconds pause) {
    if (beat_ != nullptr) beat_->store(monotonic_now_ns() + pause.count(), std::memory_order_relaxed);
  }

  // Ports, declared in the derived constructor; the base owns them.
  // `counted`: its samples count in ComponentStatus.samples_out (the camera's ground truth does not).
  // A pipeline component's ports must be those of the topic table (topics.h): its DDS
  // permissions are written from that table.
  template <class Msg>
  Output<Msg>& output(bool counted = true) {
    check_port(Topic<Msg>::spec.suffix, true);
    Output<Msg>& out = own(std::make_unique<Output<Msg>>(participant_, ctx_.run_dir, ctx_.record,
                                                         counted ? &samples_out_ : nullptr, ctx_.view_rate));
    if (!out.view_error().empty())
      log_->warn(
          "{}: a live viewer will not see it: {} (with dds.secure: remake the permissions, facetrack "
          "keystore permissions)",
          Topic<Msg>::spec.suffix, out.view_error());
    return out;
  }
  template <class Msg, std::size_t N = 64>
  Input<Msg, N>& input(ReaderRole role = ReaderRole::Component) {
    check_port(Topic<Msg>::spec.suffix, false);
    return own(std::make_unique<Input<Msg, N>>(participant_, wakeup_, role, ctx_.lockstep() ? "" : ctx_.run_dir, name_,
                                               ctx_.record));
  }

  // The lockstep protocol every pipeline stage follows:
  // - frame k is answered once; a sender that asks again (the same seq) gets the same answer
  //   re-sent (Output::answered, Output::resend), never a recomputed one;
  // - progress() after each new answer; idle() while the input is not there yet, which gives up
  //   after stall_timeout of wall time without progress;
  // - last_frame(seq): the stage's work ends after the run's last frame.
  void progress() { last_progress_ = std::chrono::steady_clock::now(); }
  void idle(std::chrono::nanoseconds wait = std::chrono::milliseconds(100));
  bool last_frame(std::uint32_t seq) const { return ctx_.lockstep() && seq + 1 >= ctx_.frames; }
  // Throws when a lockstep run has had no progress for stall_timeout.
  void check_stall() const;
  // Lockstep: true once lockstep_resend has passed since the last progress or resend.
  bool resend_due();

  // Counts a warning and logs it through `throttle`, saying how many repeats were held back.
  template <class... Args>
  void warn_throttled(Throttle& throttle, spdlog::format_string_t<Args...> format, Args&&... args) {
    ++warnings_;
    std::uint64_t suppressed = 0;
    if (!throttle.allow(suppressed)) return;
    if (suppressed == 0)
      log_->warn(format, std::forward<Args>(args)...);
    else
      log_->warn("{} ({} more since the last warning)", fmt::format(format, std::forward<Args>(args)...), suppressed);
  }

  void set_state(msg::ComponentState s);
  void report_error(const std::string& message);
  // Sets last_error without logging: for a refusal that repeats, logged through a Throttle.
  void note_error(const std::string& message);
  // A device fault the component survives (camera gone, serial port unplugged): DEGRADED with the
  // reason in last_error while it lasts, RUNNING again once it clears. Reported once per change.
  void set_device_fault(const std::string& why);
  void clear_device_fault();
  void publish_status_if_due();
  void publish_status();
  // A failed write of one of this component's files (WriteFailures): DEGRADED, naming the file,
  // once. The run goes on: recording is not what keeps the robot safe.
  void check_write_failures();

  std::atomic<std::uint64_t> samples_in_{0};
  std::atomic<std::uint64_t> samples_out_{0};
  std::atomic<std::uint64_t> samples_dropped_{0};
  std::atomic<std::uint64_t> warnings_{0};
  std::atomic<std::uint64_t> device_errors_{0};

  std::string name_;
  RunContext ctx_;
  std::shared_ptr<spdlog::logger> log_;
  Participant participant_;
  Wakeup wakeup_;

 private:
  void thread_main();
  void check_qos_events();
  // Throws std::logic_error for a port the topic table does not give this component.
  void check_port(const char* suffix, bool publishes) const;
  template <class P>
  P& own(std::unique_ptr<P> port) {
    P& ref = *port;
    ports_.push_back(std::move(port));
    return ref;
  }

  // Destroyed before the participant and the wake-up they use.
  std::vector<std::unique_ptr<Port>> ports_;
  Output<msg::ComponentStatus> status_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> finished_{false};
  std::atomic<int> state_{msg::COMPONENT_STARTING};
  mutable std::mutex error_mutex_;
  std::string last_error_;
  std::chrono::steady_clock::time_point last_status_{};
  std::chrono::steady_clock::time_point last_progress_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point last_resend_ = std::chrono::steady_clock::now();
  std::uint64_t wake_seen_ = 0;
  std::atomic<std::int64_t>* beat_ = nullptr;  // this component's heartbeat slot, when supervised
  std::uint64_t write_failures_seen_ = 0;
  std::string data_lost_;      // the last failed write of this component's files: DEGRADED for it
  bool device_fault_ = false;  // set_device_fault() until clear_device_fault(); the loop thread's
  std::uint64_t qos_events_seen_[QosEvents::kKinds] = {};  // by QosEvents::Kind
  Throttle qos_throttle_[QosEvents::kKinds];
  Wakeup* finished_signal_ = nullptr;
  std::thread thread_;
};

// Stops and joins a component's thread before deleting it, so no loop runs on a half-destroyed
// component.
struct StopAndDelete {
  void operator()(Component* c) const {
    c->request_stop();
    c->join();
    delete c;
  }
};
using ComponentPtr = std::unique_ptr<Component, StopAndDelete>;

template <class T, class... Args>
ComponentPtr make_component(Args&&... args) {
  return ComponentPtr(new T(std::forward<Args>(args)...));
}

}  // namespace facetrack::runtime

// What every component shares: its own DomainParticipant, its logger, one loop thread that no
// exception escapes, a ComponentStatus writer, and the run's clock settings.
//
// Inputs:  RunContext (DDS settings, run folder, clock mode, camera period and frame count).
// Outputs: ComponentStatus at 1 Hz and on every state change; <run_dir>/component_status_<name>.csv.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "facetrack/runtime/dds.h"
#include "facetrack/runtime/inbox.h"
#include "facetrack/runtime/log.h"
#include "facetrack/runtime/recorder.h"
#include "facetrack/runtime/topics.h"
#include "facetrackPubSubTypes.h"

namespace facetrack::runtime {

enum class ClockMode { Lockstep, Realtime };

struct RunContext {
  DdsSettings dds;
  std::string run_dir;             // CSV output folder; empty records nothing
  ClockMode clock = ClockMode::Realtime;
  std::int64_t period_ns = 33333333;  // camera period: the lockstep step
  std::uint32_t frames = 900;         // frames in a run (duration / period)
  double stall_timeout = 10.0;        // s of wall time without input before a lockstep run gives up
  // Lockstep never waits on one lost sample: the driver re-sends the RobotState it waits on after
  // this long, and every stage answers an input it has already answered by re-sending its output.
  // Resends are not recorded, so the logged run is unchanged. (Fast DDS 2.9 can lose a reliable
  // transient-local sample to a late-joining reader: eProsima/Fast-DDS#3822.)
  double lockstep_resend = 0.25;      // s of wall time
  bool lockstep() const { return clock == ClockMode::Lockstep; }
  std::int64_t stamp_of(std::uint32_t seq) const { return static_cast<std::int64_t>(seq) * period_ns; }
};

// Nanoseconds on the system clock: the real-time clock every process agrees on.
std::int64_t system_now_ns();

class Component {
 public:
  Component(const std::string& name, const RunContext& ctx);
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
  // Waits for input or the timeout; true while the component should keep going.
  bool wait_for_input(std::chrono::nanoseconds timeout);
  // Throws when a lockstep run has had no input for stall_timeout.
  void check_stall(std::chrono::steady_clock::time_point last_progress) const;

  // Counts a warning and logs it through `throttle`, saying how many repeats were held back.
  template <class... Args>
  void warn_throttled(Throttle& throttle, spdlog::format_string_t<Args...> format, Args&&... args) {
    ++warnings_;
    std::uint64_t suppressed = 0;
    if (!throttle.allow(suppressed)) return;
    if (suppressed == 0)
      log_->warn(format, std::forward<Args>(args)...);
    else
      log_->warn("{} ({} more since the last warning)",
                 fmt::format(format, std::forward<Args>(args)...), suppressed);
  }

  void set_state(msg::ComponentState s);
  void report_error(const std::string& message);
  // A device fault the component survives (camera gone, serial port unplugged): DEGRADED with the
  // reason in last_error while it lasts, RUNNING again once it clears. Reported once per change.
  void set_device_fault(const std::string& why);
  void clear_device_fault();
  void publish_status_if_due();
  void publish_status();

  std::atomic<std::uint64_t> samples_in_{0};
  std::atomic<std::uint64_t> samples_out_{0};
  std::atomic<std::uint64_t> samples_dropped_{0};
  std::atomic<std::uint64_t> warnings_{0};
  std::atomic<std::uint64_t> device_errors_{0};

  std::string name_;
  RunContext ctx_;
  TopicNames topics_;
  std::shared_ptr<spdlog::logger> log_;
  Participant participant_;
  Wakeup wakeup_;

 private:
  void thread_main();

  Writer<msg::ComponentStatusPubSubType> status_writer_;
  CsvRecorder status_csv_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> finished_{false};
  std::atomic<int> state_{msg::COMPONENT_STARTING};
  mutable std::mutex error_mutex_;
  std::string last_error_;
  std::chrono::steady_clock::time_point last_status_{};
  std::uint64_t wake_seen_ = 0;
  Wakeup* finished_signal_ = nullptr;
  std::thread thread_;
};

}  // namespace facetrack::runtime

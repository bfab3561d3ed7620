#include "facetrack/runtime/component.h"

#include <algorithm>
#include <cstdint>
#include <stdexcept>

namespace facetrack::runtime {

std::int64_t system_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

Component::Component(const std::string& name, const RunContext& ctx)
    : name_(name),
      ctx_(ctx),
      log_(component_logger(name)),
      participant_(ctx.dds, name, ctx.lockstep()),
      status_(participant_, ctx.run_dir, ctx.record, nullptr, 0.0, "component_status_" + name),
      beat_(heartbeat_slot(name)) {}

void Component::check_port(const char* suffix, bool publishes) const {
  const auto& pipeline = pipeline_components();
  if (std::find(pipeline.begin(), pipeline.end(), name_) == pipeline.end()) return;  // a test's own component
  bool listed = false;
  if (publishes) {
    for (const auto& t : topic_table()) listed = listed || (t.suffix == suffix && t.publisher == name_);
  } else {
    const auto& reads = topics_read_by(name_);
    listed = std::find(reads.begin(), reads.end(), suffix) != reads.end();
  }
  if (!listed)
    throw std::logic_error(name_ + (publishes ? " publishes " : " reads ") + suffix +
                           ", which the topic table (topics.h) does not give it: its DDS permissions would refuse it");
}

Component::~Component() {
  request_stop();
  join();
}

void Component::start(Wakeup* finished) {
  finished_signal_ = finished;
  thread_ = std::thread([this] { thread_main(); });
}

void Component::request_stop() {
  stop_.store(true);
  wakeup_.notify();
}

void Component::join() {
  if (thread_.joinable()) thread_.join();
}

std::string Component::last_error() const {
  std::lock_guard<std::mutex> lock(error_mutex_);
  return last_error_;
}

void Component::thread_main() {
  // Nothing may escape this thread: an exception here would terminate every component of a
  // composed process, with the robot possibly still moving.
  try {
    beat();  // watched from here: construction (devices, models) is not
    set_state(msg::COMPONENT_RUNNING);
    progress();
    run();
    // Done: what follows (discovery's last wait, the devices' zero) waits on purpose.
    if (beat_ != nullptr) beat_->store(INT64_MAX, std::memory_order_relaxed);
    // A lockstep run is over in about a second: a reader whose discovery is still under way
    // (a recorder on a loaded host) would miss the whole run. Its writers keep every sample; this
    // lets such a reader match, and the writers then wait for it to acknowledge them all.
    if (ctx_.lockstep())
      participant_.discovery().wait_for_peer_endpoints(std::chrono::steady_clock::now() + std::chrono::seconds(2),
                                                       std::chrono::milliseconds(50));
    set_state(msg::COMPONENT_DONE);
  } catch (const std::exception& e) {
    report_error(e.what());
    set_state(msg::COMPONENT_FAULT);
  } catch (...) {
    report_error("unknown exception");
    set_state(msg::COMPONENT_FAULT);
  }
  if (beat_ != nullptr) beat_->store(INT64_MAX, std::memory_order_relaxed);  // however run() ended
  try {
    on_exit();
  } catch (const std::exception& e) {
    report_error(std::string("on exit: ") + e.what());
  } catch (...) {
    report_error("on exit: unknown exception");
  }
  try {
    publish_status();
  } catch (...) {
  }
  finished_.store(true);
  if (finished_signal_ != nullptr) finished_signal_->notify();
}

bool Component::wait_for_input(std::chrono::nanoseconds timeout) {
  beat();
  wakeup_.wait(wake_seen_, timeout);
  publish_status_if_due();
  return !stopping();
}

void Component::idle(std::chrono::nanoseconds wait) {
  check_stall();
  wait_for_input(wait);
}

bool Component::resend_due() {
  const auto now = std::chrono::steady_clock::now();
  const auto resend = std::chrono::duration<double>(ctx_.lockstep_resend);
  if (!ctx_.lockstep() || now - std::max(last_progress_, last_resend_) <= resend) return false;
  last_resend_ = now;
  return true;
}

void Component::check_stall() const {
  if (!ctx_.lockstep()) return;
  const double idle = std::chrono::duration<double>(std::chrono::steady_clock::now() - last_progress_).count();
  if (idle > ctx_.stall_timeout)
    throw std::runtime_error("lockstep stalled: no input for " + std::to_string(ctx_.stall_timeout) +
                             " s (is every component running on domain " + std::to_string(ctx_.dds.domain) + "?)");
}

void Component::set_state(msg::ComponentState s) {
  state_.store(s);
  publish_status();
}

void Component::report_error(const std::string& message) {
  {
    std::lock_guard<std::mutex> lock(error_mutex_);
    last_error_ = message;
  }
  log_->error("{}", message);
}

void Component::note_error(const std::string& message) {
  std::lock_guard<std::mutex> lock(error_mutex_);
  last_error_ = message;
}

void Component::set_device_fault(const std::string& why) {
  if (device_fault_ && why == last_error()) return;
  device_fault_ = true;
  report_error(why);
  set_state(msg::COMPONENT_DEGRADED);
}

void Component::clear_device_fault() {
  // Called on every good frame or read: a no-op unless a device fault is set (not for the
  // DEGRADED of a recording that ended, which stays).
  if (!device_fault_) return;
  device_fault_ = false;
  log_->info("device fault cleared");
  {
    // ComponentStatus says what is wrong now: a fault that has cleared is not its last_error. A
    // recording that ended stays ended: DEGRADED for that.
    std::lock_guard<std::mutex> lock(error_mutex_);
    last_error_ = data_lost_;
  }
  set_state(data_lost_.empty() ? msg::COMPONENT_RUNNING : msg::COMPONENT_DEGRADED);
}

void Component::check_qos_events() {
  // A missed deadline or a lost writer on the command path, a malformed sample (also counted as
  // dropped), or a participant DDS Security refused: counted as a warning, logged (each kind
  // throttled on its own), and the reason kept in last_error for ComponentStatus. Not while
  // stopping: a pipeline that ends goes quiet on purpose.
  auto& events = participant_.qos_events();
  for (const auto kind : {runtime::QosEvents::Deadline, runtime::QosEvents::Liveliness, runtime::QosEvents::Malformed,
                          runtime::QosEvents::Unauthenticated}) {
    const std::uint64_t n = events.count(kind);
    if (n == qos_events_seen_[kind]) continue;
    // A malformed sample is input that was dropped, whenever it came.
    if (kind == runtime::QosEvents::Malformed) samples_dropped_ += n - qos_events_seen_[kind];
    qos_events_seen_[kind] = n;
    if (stopping()) continue;
    const std::string what = events.last(kind);
    note_error(what);
    warn_throttled(qos_throttle_[kind], "{}", what);
  }
}

void Component::check_write_failures() {
  if (WriteFailures::count() == write_failures_seen_) return;
  // Which files are this component's: its status, the topics it publishes, what it received.
  auto mine = [this](const std::string& path) {
    std::string stem = path.substr(path.rfind('/') + 1);
    stem = stem.substr(0, stem.find(".csv"));
    if (stem == "component_status_" + name_) return true;
    const std::string by = "_by_" + name_;
    if (stem.rfind("received_", 0) == 0 && stem.size() > by.size() &&
        stem.compare(stem.size() - by.size(), by.size(), by) == 0)
      return true;
    for (const auto& t : topic_table())
      if (t.publisher == name_ && t.suffix == stem) return true;
    return false;
  };
  const auto all = WriteFailures::all();  // allocates: only once a write has failed
  for (std::size_t i = write_failures_seen_; i < all.size(); ++i) {
    const auto& f = all[i];
    if (!mine(f.path)) continue;
    data_lost_ = f.path + ": recording ended: " + f.why + " (the file ends at its last whole row; control goes on)";
    report_error(data_lost_);
    WriteFailures::reported(i);
    set_state(msg::COMPONENT_DEGRADED);
  }
  write_failures_seen_ = all.size();
}

void Component::publish_status_if_due() {
  check_qos_events();
  check_write_failures();
  const auto now = std::chrono::steady_clock::now();
  if (now - last_status_ >= std::chrono::seconds(1)) publish_status();
}

void Component::publish_status() {
  last_status_ = std::chrono::steady_clock::now();
  msg::ComponentStatus s;
  s.stamp_ns(system_now_ns());
  s.name(name_);
  s.state(static_cast<msg::ComponentState>(state_.load()));
  s.samples_in(samples_in_.load());
  s.samples_out(samples_out_.load());
  s.samples_dropped(samples_dropped_.load());
  s.warnings(warnings_.load());
  s.device_errors(device_errors_.load());
  {
    std::lock_guard<std::mutex> lock(error_mutex_);
    s.last_error(last_error_.substr(0, 255));
  }
  status_.publish(s);
}

}  // namespace facetrack::runtime

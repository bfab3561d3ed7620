#include "facetrack/base_tilt_driver/node.h"

#include <limits>

#include <stdexcept>

#include "facetrack/base_tilt_driver/convert.h"
#include "facetrack/base_tilt_driver/serial.h"

namespace facetrack::base_tilt_driver {

BaseTiltDriverNode::BaseTiltDriverNode(const runtime::RunContext& ctx, const DriverConfig& config)
    : Component("base_tilt_driver", ctx),
      config_(config),
      base_(config.open_base()),
      tilt_(config.open_tilt()),
      core_(config, *base_, *tilt_),
      // Every writer matches, a stranger's too, so a second one is seen and refused (the
      // one-writer rule); the watchdog, not a DDS deadline, guards the command stream.
      commands_(input<msg::WheelCommand>(runtime::ReaderRole::AnyWriter)),
      states_(output<msg::RobotState>()) {}

void BaseTiltDriverNode::run() {
  if (ctx_.lockstep())
    run_lockstep();
  else
    run_realtime();
}

void BaseTiltDriverNode::on_exit() {
  core_.shutdown(now_ns_);
  log_->info("stopped: zero speeds written to {}", core_.describe());
}

void BaseTiltDriverNode::publish_state(std::uint32_t seq, std::int64_t stamp_ns, const HardwareState& hw) {
  states_.publish(to_msg(hw, config_.context.wheel_base, core_.status(), stamp_ns, seq, last_command_seq_));
}

void BaseTiltDriverNode::run_lockstep() {
  HardwareState hw;
  now_ns_ = 0;
  core_.update(now_ns_, hw);
  publish_state(0, now_ns_, hw);
  std::uint32_t expected = 0;
  while (!stopping() && expected < ctx_.frames) {
    msg::WheelCommand cmd;
    if (!commands_.pop(cmd)) {
      if (resend_due()) {
        states_.resend();  // ask the pipeline again for frame `expected`
        warn_throttled(resend_throttle_, "no WheelCommand for frame {} yet; re-sent RobotState {}", expected,
                       states_.last().seq());
      }
      idle(std::chrono::milliseconds(50));
      continue;
    }
    ++samples_in_;
    if (cmd.seq() < expected) continue;  // an answer to a re-send, already applied
    if (cmd.seq() > expected) {
      ++samples_dropped_;
      log_->warn("ignored WheelCommand seq {}: expected seq {}", cmd.seq(), expected);
      continue;
    }
    account(cmd, core_.command(ctx_.stamp_of(expected), to_core(cmd)));
    last_command_seq_ = cmd.seq();
    ++expected;
    now_ns_ = ctx_.stamp_of(expected);
    core_.update(now_ns_, hw);
    publish_state(expected, now_ns_, hw);
    progress();
  }
}

void BaseTiltDriverNode::account(const msg::WheelCommand& cmd, CommandOutcome outcome) {
  if (outcome == CommandOutcome::Limited) {
    ++limited_;
    return;  // shaping, not a refusal: the accel limits and the braking into a stop
  }
  if (!refused(outcome)) return;
  ++samples_dropped_;
  ++warnings_;
  // A flood of refusals is counted in full; its reason is written (and logged) once a second,
  // and at once when the kind changes, so last_error always names the latest kind.
  std::uint64_t suppressed = 0;
  const bool due = reject_throttle_.allow(suppressed);
  if (!due && outcome == last_refusal_) return;
  last_refusal_ = outcome;
  std::string why;
  if (outcome == CommandOutcome::Rejected)
    why = fmt::format(
        "WheelCommand seq {} has a non-finite speed (v_left {}, v_right {}, w_t {}): rejected, robot stopped",
        cmd.seq(), cmd.v_left(), cmd.v_right(), cmd.w_t());
  else if (outcome == CommandOutcome::Beyond)
    why = fmt::format(
        "WheelCommand seq {} beyond the limits (v_left {}, v_right {} against {} m/s; w_t {} against {} rad/s): "
        "refused, robot stopped",
        cmd.seq(), cmd.v_left(), cmd.v_right(), config_.max_wheel_speed, cmd.w_t(), config_.max_tilt_rate);
  else
    why = fmt::format("WheelCommand seq {} drives the tilt (w_t {}) into its stop (range [{}, {}] rad): tilt refused",
                      cmd.seq(), cmd.w_t(), config_.context.tilt_min, config_.context.tilt_max);
  note_error(why);
  log_->warn("{} ({} refused so far)", why, samples_dropped_.load());
}

bool BaseTiltDriverNode::check_writers(std::chrono::steady_clock::time_point now) {
  // Cheap while all is well: an atomic count and a generation. The writers are named (and a dead
  // process's told apart, which allocates) only when the matched set has changed with more than
  // one in it, and ten times a second while two command the robot.
  if (!second_writer_) {
    const std::uint64_t generation = commands_.writers_generation();
    if (commands_.matched_writers() <= 1 || generation == writers_seen_) return false;
    writers_seen_ = generation;
  } else {
    if (now - last_writer_check_ < std::chrono::milliseconds(100)) return true;
  }
  last_writer_check_ = now;
  // A writer commands while it has matched or sent within command_timeout: a stranger that went
  // quiet releases the robot then, not when its participant's lease ends. The release goes to
  // our own quantizer only: while it is the quiet one (restarting), a stranger still writing
  // keeps the robot stopped rather than taking it over.
  const auto quiet = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(config_.command_timeout));
  const std::string ours = runtime::participant_name(ctx_.dds.robot, "quantizer_robust_law");
  std::size_t active = 0, foreign = 0;
  std::string names;
  for (const auto& w : commands_.live_writers()) {
    if (now - w.last > quiet) continue;
    ++active;
    if (w.who.participant != ours) ++foreign;
    names += (names.empty() ? "" : "; ") + w.who.describe();
  }
  if (active > 1 && !second_writer_) {
    second_writer_ = true;
    core_.stop(now_ns_);
    set_device_fault(
        fmt::format("{} writers on {} ({}): robot stopped until one remains", active, commands_.topic(), names));
  } else if (active <= 1 && foreign == 0 && second_writer_) {
    second_writer_ = false;
    writers_seen_ = commands_.writers_generation();
    clear_device_fault();
    log_->warn("one writer on {} again; waiting for a fresh command", commands_.topic());
  }
  return second_writer_;
}

bool BaseTiltDriverNode::take_command(std::chrono::steady_clock::time_point now, const msg::WheelCommand& cmd,
                                      std::int64_t& reconnected_ns) {
  const std::int64_t timeout_ns = static_cast<std::int64_t>(config_.command_timeout * 1e9);
  if (check_writers(now)) {
    // Nothing moves while two command it, and afterwards only on a command captured later.
    ++samples_dropped_;
    reconnected_ns = now_ns_;
    return false;
  }
  // A stamp from anyone: one too far from now to subtract is as stale as can be.
  std::int64_t age = 0;
  const bool overflow = __builtin_sub_overflow(now_ns_, cmd.stamp_ns(), &age);
  if (overflow) age = std::numeric_limits<std::int64_t>::max();
  if (age > timeout_ns || age < -timeout_ns || cmd.stamp_ns() < reconnected_ns) {
    ++samples_dropped_;
    warn_throttled(stale_throttle_,
                   "ignored WheelCommand seq {}: {:.3f} s old (command_timeout {:.3f} s), or from before the last "
                   "reconnection",
                   cmd.seq(), static_cast<double>(age) * 1e-9, config_.command_timeout);
    return false;
  }
  account(cmd, core_.command(now_ns_, to_core(cmd)));
  last_command_seq_ = cmd.seq();
  return true;
}

namespace {
// The longest a reconnection may block the loop before the supervisor takes it as hung: a
// device's open and first answer (Create 2: first_frame_timeout, 1 s; Dynamixel: its pings).
constexpr std::chrono::seconds kReconnectAllowance{5};
}  // namespace

void BaseTiltDriverNode::run_realtime() {
  const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / config_.rate));
  const std::int64_t timeout_ns = static_cast<std::int64_t>(config_.command_timeout * 1e9);
  const auto reconnect = std::chrono::duration<double>(config_.reconnect_period);
  auto next = std::chrono::steady_clock::now();
  auto last_attempt = next;
  std::uint32_t seq = 0;
  bool faulted = false;
  std::int64_t reconnected_ns = 0;  // commands captured before this are stale
  // The watchdog fires on time, not on the next tick: the loop also wakes at its deadline.
  const auto timeout = std::chrono::nanoseconds(timeout_ns);
  auto watchdog_at = std::chrono::steady_clock::time_point::max();
  // A command goes to the devices the moment it arrives, not at the next tick: the tick (the
  // RobotState rate) would add up to a period of latency (measured: 10.5 ms p50 at 50 Hz). But
  // never more often than every kMinCommandGap, whatever a writer sends: a flood of commands must
  // not flood the serial links too. Within the gap the newest waits, and the loop wakes for it.
  constexpr auto kMinCommandGap = std::chrono::milliseconds(5);
  auto last_applied = next - kMinCommandGap;  // (time_point::min() would overflow the subtraction)
  msg::WheelCommand pending;
  bool have_pending = false;
  HardwareState hw;
  auto enter_fault = [&](std::chrono::steady_clock::time_point now) {
    faulted = true;
    have_pending = false;
    last_attempt = now;
    const std::string why = core_.safety_event().empty() ? "device gone" : core_.safety_event();
    set_device_fault(core_.describe() + ": " + why + "; speeds zeroed, reconnecting");
  };
  while (!stopping()) {
    const auto now_tp = std::chrono::steady_clock::now();
    now_ns_ = runtime::system_now_ns();
    if (!faulted) {
      msg::WheelCommand newer;
      if (commands_.pop_latest(newer)) {
        ++samples_in_;
        if (have_pending) ++samples_dropped_;  // superseded within the gap, never applied
        pending = newer;
        have_pending = true;
      }
      if (have_pending && now_tp - last_applied >= kMinCommandGap) {
        have_pending = false;
        last_applied = now_tp;
        if (take_command(now_tp, pending, reconnected_ns))
          watchdog_at = now_tp + timeout + std::chrono::milliseconds(1);
        if (core_.status() == DriverStatus::Fault) enter_fault(now_tp);  // the write failed: at once
      }
    }
    auto wake = std::min(next, watchdog_at);
    if (have_pending) wake = std::min(wake, last_applied + kMinCommandGap);
    if (now_tp < wake) {
      wait_for_input(wake - now_tp);
      continue;
    }
    const bool tick = now_tp >= next, watchdog = now_tp >= watchdog_at;
    if (!tick && !watchdog) continue;  // woken for a command that waited out the gap
    // A stall (SIGSTOP, a slow device) is not made up for: one fresh RobotState on waking, never
    // a backlog of stale ones.
    if (tick) next = next + period > now_tp ? next + period : now_tp + period;
    if (watchdog) watchdog_at = std::chrono::steady_clock::time_point::max();
    if (faulted) {
      msg::WheelCommand ignored;
      commands_.pop_latest(ignored);  // nothing moves while the hardware is faulted
      if (now_tp - last_attempt >= reconnect) {
        last_attempt = now_tp;
        try {
          // Opening waits for the device (a Create 2's first sensor frame: up to a second); the
          // speeds are zero meanwhile, and the wait is no hang.
          beat_ahead(kReconnectAllowance);
          core_.reconnect();
          faulted = false;
          reconnected_ns = now_ns_;
          clear_device_fault();
          log_->warn("{}: reconnected; waiting for a fresh command", core_.describe());
        } catch (const SerialError& e) {
          warn_throttled(reconnect_throttle_, "reconnecting: {}", e.what());
        }
      }
      publish_state(seq++, now_ns_, hw);
      continue;
    }
    // A second writer stops the robot even while no command comes; afterwards only a command
    // captured later moves it.
    if (check_writers(now_tp)) reconnected_ns = now_ns_;
    const DriverStatus before = core_.status();
    const DriverStatus status = core_.update(now_ns_, hw);
    if (status == DriverStatus::WatchdogStop && before != DriverStatus::WatchdogStop)
      log_->warn("watchdog: no WheelCommand for {:.3f} s, speeds set to zero", config_.command_timeout);
    if (status == DriverStatus::Fault) enter_fault(now_tp);
    device_errors_.store(core_.device_errors());
    publish_state(seq++, now_ns_, hw);
  }
}

}  // namespace facetrack::base_tilt_driver

#include "facetrack/base_tilt_driver/driver.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace facetrack::base_tilt_driver {

DriverConfig::DriverConfig() {
  for (const auto& e : BaseRegistry::instance().entries()) bases[e.name] = e.options();
  for (const auto& e : TiltRegistry::instance().entries()) tilts[e.name] = e.options();
}

DriverCore::DriverCore(const DriverConfig& config, BaseBackend& base, TiltBackend& tilt)
    : timeout_ns_(static_cast<std::int64_t>(std::llround(config.command_timeout * 1e9))),
      max_wheel_(config.max_wheel_speed),
      max_tilt_(config.max_tilt_rate),
      wheel_accel_(config.max_wheel_accel),
      tilt_accel_(config.max_tilt_accel),
      read_period_(config.read_period),
      tilt_step_(config.tilt_step),
      tilt_min_(config.context.tilt_min),
      tilt_max_(config.context.tilt_max),
      base_(base),
      tilt_(tilt),
      phi_(0.0) {
  base_.configure();
  tilt_.configure();
  base_.activate();
  tilt_.activate();
}

std::string DriverCore::describe() const { return base_.describe() + " + " + tilt_.describe(); }

void DriverCore::write(std::int64_t now_ns, const WheelSpeeds& speeds) {
  current_ = speeds;
  bool ok = base_.write(now_ns, speeds.v_left, speeds.v_right);
  ok = tilt_.write(now_ns, speeds.w_t, phi_) && ok;
  if (!ok) status_ = DriverStatus::Fault;
}

bool DriverCore::read(std::int64_t now_ns, HardwareState& state) {
  BaseReading r;
  if (!base_.read(now_ns, r)) return false;
  state.pose.z = r.pose.z;
  state.pose.x = r.pose.x;
  state.pose.theta = r.pose.theta;
  state.measured.v_left = r.v_left;
  state.measured.v_right = r.v_right;
  safety_ = r.safety_stop ? r.event : "";
  double w_t = 0.0;
  if (!tilt_.read(now_ns, phi_, w_t)) return false;
  last_read_ns_ = now_ns;
  state.pose.phi = phi_;
  state.measured.w_t = w_t;
  return safety_.empty();
}

namespace {

// Speeding up (a larger magnitude, or the other sign) by at most `step`; slowing down is free.
double accelerate(double current, double target, double step) {
  const bool same_side = (current >= 0.0) == (target >= 0.0);
  const double from = same_side ? std::abs(current) : 0.0;
  const double allowed = from + step;
  return std::abs(target) <= allowed ? target : std::copysign(allowed, target);
}

}  // namespace

double DriverCore::brake(double w_t, double phi) const {
  // Toward a stop, no faster than the tilt can stop in the angle left, and never further before
  // the next read than half that angle (a late read, in real time, must not pass it either).
  const auto toward_stop = [&](double left) {
    left = std::max(0.0, left);
    return std::min(std::sqrt(2.0 * tilt_accel_ * left), left / (2.0 * read_period_));
  };
  if (w_t > 0.0) return std::min(w_t, toward_stop(tilt_max_ - phi));
  if (w_t < 0.0) return std::max(w_t, -toward_stop(phi - tilt_min_));
  return w_t;
}

CommandOutcome DriverCore::command(std::int64_t now_ns, const WheelSpeeds& speeds) {
  // The acceleration allowed is over the time since the previous command; the driver's own writes
  // between two (the tilt held at a stop, the watchdog's zero) never shrink it.
  const std::int64_t previous_ns = have_command_ ? last_command_ns_ : -1;
  last_command_ns_ = now_ns;
  have_command_ = true;
  const auto stop = [&](CommandOutcome why) {
    write(now_ns, WheelSpeeds{});
    if (status_ != DriverStatus::Fault) status_ = DriverStatus::Ok;
    return why;
  };
  if (!std::isfinite(speeds.v_left) || !std::isfinite(speeds.v_right) || !std::isfinite(speeds.w_t))
    return stop(CommandOutcome::Rejected);
  // Our quantizer never sends more than its limit: beyond it is a stranger's or a bug's command.
  constexpr double kTolerance = 1e-9;
  if (std::abs(speeds.v_left) > max_wheel_ * (1 + kTolerance) ||
      std::abs(speeds.v_right) > max_wheel_ * (1 + kTolerance) || std::abs(speeds.w_t) > max_tilt_ * (1 + kTolerance))
    return stop(CommandOutcome::Beyond);
  WheelSpeeds s = speeds;
  s.v_left = std::clamp(s.v_left, -max_wheel_, max_wheel_);
  s.v_right = std::clamp(s.v_right, -max_wheel_, max_wheel_);
  s.w_t = std::clamp(s.w_t, -max_tilt_, max_tilt_);
  CommandOutcome outcome = CommandOutcome::Applied;
  // The mechanism's range: never drive further into a stop. Braking approaches a stop without
  // ever reaching it exactly, so within kStopMargin is at it.
  constexpr double kStopMargin = 1e-4;  // rad
  if ((phi_ >= tilt_max_ - kStopMargin && s.w_t > 0.0) || (phi_ <= tilt_min_ + kStopMargin && s.w_t < 0.0)) {
    if (std::abs(s.w_t) > tilt_step_ * (1 + kTolerance)) outcome = CommandOutcome::TiltAtStop;
    s.w_t = 0.0;
  }
  // Time since the previous command, capped: after a long pause a command may not jump further than a
  // tenth of a second's acceleration.
  const double dt = previous_ns < 0 ? 0.1 : std::clamp(static_cast<double>(now_ns - previous_ns) * 1e-9, 0.0, 0.1);
  const WheelSpeeds asked = s;
  s.v_left = accelerate(current_.v_left, s.v_left, wheel_accel_ * dt);
  s.v_right = accelerate(current_.v_right, s.v_right, wheel_accel_ * dt);
  s.w_t = accelerate(current_.w_t, s.w_t, tilt_accel_ * dt);
  s.w_t = brake(s.w_t, phi_ + current_.w_t * std::max(0.0, static_cast<double>(now_ns - last_read_ns_) * 1e-9));
  write(now_ns, s);
  if (status_ != DriverStatus::Fault) status_ = DriverStatus::Ok;
  const bool shaped = s.v_left != asked.v_left || s.v_right != asked.v_right || s.w_t != asked.w_t;
  return outcome == CommandOutcome::Applied && shaped ? CommandOutcome::Limited : outcome;
}

DriverStatus DriverCore::update(std::int64_t now_ns, HardwareState& state) {
  if (!read(now_ns, state)) {
    status_ = DriverStatus::Fault;
    write(now_ns, WheelSpeeds{});  // best effort: the device may be gone
    state.measured = WheelSpeeds{};
    have_command_ = false;
    return status_;
  }
  // A tilt moving toward a stop is braked on every read, whatever the command in force: held at
  // zero there, slowed before it.
  if (const double braked = brake(current_.w_t, phi_); braked != current_.w_t) {
    WheelSpeeds held = current_;
    held.w_t = braked;
    write(now_ns, held);
    state.measured.w_t = braked;
  }
  if (have_command_ && status_ == DriverStatus::Ok && now_ns - last_command_ns_ > timeout_ns_) {
    write(now_ns, WheelSpeeds{});
    if (status_ != DriverStatus::Fault) status_ = DriverStatus::WatchdogStop;
    state.measured = WheelSpeeds{};
  }
  return status_;
}

void DriverCore::reconnect() {
  base_.configure();
  tilt_.configure();
  safety_.clear();
  have_command_ = false;
  status_ = DriverStatus::Idle;
}

void DriverCore::stop(std::int64_t now_ns) {
  write(now_ns, WheelSpeeds{});
  have_command_ = false;
  if (status_ != DriverStatus::Fault) status_ = DriverStatus::Idle;
}

void DriverCore::shutdown(std::int64_t now_ns) {
  write(now_ns, WheelSpeeds{});
  base_.deactivate();
  tilt_.deactivate();
}

}  // namespace facetrack::base_tilt_driver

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
  state.pose.phi = phi_;
  state.measured.w_t = w_t;
  return safety_.empty();
}

CommandOutcome DriverCore::command(std::int64_t now_ns, const WheelSpeeds& speeds) {
  last_command_ns_ = now_ns;
  have_command_ = true;
  if (!std::isfinite(speeds.v_left) || !std::isfinite(speeds.v_right) || !std::isfinite(speeds.w_t)) {
    write(now_ns, WheelSpeeds{});
    if (status_ != DriverStatus::Fault) status_ = DriverStatus::Ok;
    return CommandOutcome::Rejected;
  }
  WheelSpeeds s = speeds;
  s.v_left = std::clamp(s.v_left, -max_wheel_, max_wheel_);
  s.v_right = std::clamp(s.v_right, -max_wheel_, max_wheel_);
  s.w_t = std::clamp(s.w_t, -max_tilt_, max_tilt_);
  // The mechanism's range: never drive further into a stop.
  if ((phi_ >= tilt_max_ && s.w_t > 0.0) || (phi_ <= tilt_min_ && s.w_t < 0.0)) s.w_t = 0.0;
  write(now_ns, s);
  if (status_ != DriverStatus::Fault) status_ = DriverStatus::Ok;
  const bool clamped = s.v_left != speeds.v_left || s.v_right != speeds.v_right || s.w_t != speeds.w_t;
  return clamped ? CommandOutcome::Clamped : CommandOutcome::Applied;
}

DriverStatus DriverCore::update(std::int64_t now_ns, HardwareState& state) {
  if (!read(now_ns, state)) {
    status_ = DriverStatus::Fault;
    write(now_ns, WheelSpeeds{});  // best effort: the device may be gone
    state.measured = WheelSpeeds{};
    have_command_ = false;
    return status_;
  }
  if ((phi_ >= tilt_max_ && current_.w_t > 0.0) || (phi_ <= tilt_min_ && current_.w_t < 0.0)) {
    WheelSpeeds held = current_;
    held.w_t = 0.0;
    write(now_ns, held);
    state.measured.w_t = 0.0;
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

void DriverCore::shutdown(std::int64_t now_ns) {
  write(now_ns, WheelSpeeds{});
  base_.deactivate();
  tilt_.deactivate();
}

}  // namespace facetrack::base_tilt_driver

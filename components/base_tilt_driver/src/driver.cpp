#include "facetrack/base_tilt_driver/driver.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace facetrack::base_tilt_driver {

DriverCore::DriverCore(const DriverConfig& config, BaseTiltHardware& hardware)
    : timeout_ns_(static_cast<std::int64_t>(std::llround(config.command_timeout * 1e9))),
      max_wheel_(config.max_wheel_speed),
      max_tilt_(config.max_tilt_rate),
      hardware_(hardware) {
  if (hardware_.configure() != HwStatus::Ok || hardware_.activate() != HwStatus::Ok)
    throw std::runtime_error(hardware_.describe() + ": cannot configure and activate");
}

void DriverCore::write(std::int64_t now_ns, const WheelSpeeds& speeds) {
  if (hardware_.write(now_ns, speeds) != HwStatus::Ok) status_ = DriverStatus::Fault;
}

bool DriverCore::command(std::int64_t now_ns, const WheelSpeeds& speeds) {
  WheelSpeeds s = speeds;
  // A non-finite speed is no command at all: stop.
  if (!std::isfinite(s.v_left) || !std::isfinite(s.v_right) || !std::isfinite(s.w_t)) s = WheelSpeeds{};
  s.v_left = std::clamp(s.v_left, -max_wheel_, max_wheel_);
  s.v_right = std::clamp(s.v_right, -max_wheel_, max_wheel_);
  s.w_t = std::clamp(s.w_t, -max_tilt_, max_tilt_);
  last_command_ns_ = now_ns;
  have_command_ = true;
  write(now_ns, s);
  if (status_ != DriverStatus::Fault) status_ = DriverStatus::Ok;
  return s.v_left != speeds.v_left || s.v_right != speeds.v_right || s.w_t != speeds.w_t;
}

DriverStatus DriverCore::update(std::int64_t now_ns, HardwareState& state) {
  if (hardware_.read(now_ns, state) != HwStatus::Ok) {
    status_ = DriverStatus::Fault;
    write(now_ns, WheelSpeeds{});  // best effort: the device may be gone
    state.measured = WheelSpeeds{};
    have_command_ = false;
    return status_;
  }
  if (have_command_ && status_ == DriverStatus::Ok && now_ns - last_command_ns_ > timeout_ns_) {
    write(now_ns, WheelSpeeds{});
    if (status_ != DriverStatus::Fault) status_ = DriverStatus::WatchdogStop;
    state.measured = WheelSpeeds{};
  }
  return status_;
}

void DriverCore::reset() {
  have_command_ = false;
  status_ = DriverStatus::Idle;
}

void DriverCore::shutdown(std::int64_t now_ns) {
  write(now_ns, WheelSpeeds{});
  hardware_.deactivate();
}

}  // namespace facetrack::base_tilt_driver

#include "facetrack/base_tilt_driver/convert.h"

namespace facetrack::base_tilt_driver {

static_assert(static_cast<int>(DriverStatus::WatchdogStop) == msg::DRIVER_WATCHDOG_STOP);
static_assert(static_cast<int>(DriverStatus::Idle) == msg::DRIVER_IDLE);

WheelSpeeds to_core(const msg::WheelCommand& cmd) { return {cmd.v_left(), cmd.v_right(), cmd.w_t()}; }

msg::RobotState to_msg(const HardwareState& hw, double wheel_base, DriverStatus status,
                       std::int64_t stamp_ns, std::uint32_t seq, std::uint32_t last_command_seq) {
  msg::RobotState s;
  s.stamp_ns(stamp_ns);
  s.seq(seq);
  s.z(hw.pose.z);
  s.x(hw.pose.x);
  s.theta(hw.pose.theta);
  s.phi(hw.pose.phi);
  s.v_left(hw.measured.v_left);
  s.v_right(hw.measured.v_right);
  s.v((hw.measured.v_left + hw.measured.v_right) / 2.0);
  s.w((hw.measured.v_right - hw.measured.v_left) / wheel_base);
  s.w_t(hw.measured.w_t);
  s.last_command_seq(last_command_seq);
  s.status(static_cast<msg::DriverStatus>(status));
  return s;
}

HardwareState to_core(const msg::RobotState& s) {
  HardwareState hw;
  hw.pose = {s.z(), s.x(), s.theta(), s.phi()};
  hw.measured = {s.v_left(), s.v_right(), s.w_t()};
  return hw;
}

}  // namespace facetrack::base_tilt_driver

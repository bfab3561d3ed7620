#include "facetrack/base_tilt_driver/convert.h"

#include "facetrack/runtime/convert.h"

namespace facetrack::base_tilt_driver {

static_assert(static_cast<int>(DriverStatus::WatchdogStop) == msg::DRIVER_WATCHDOG_STOP);
static_assert(static_cast<int>(DriverStatus::Idle) == msg::DRIVER_IDLE);

namespace {

// Every field a RobotState carries of the hardware state, both ways.
constexpr auto state_fields = [](auto& s, auto& hw, auto copy) {
  copy(s.z(), hw.pose.z), copy(s.x(), hw.pose.x), copy(s.theta(), hw.pose.theta), copy(s.phi(), hw.pose.phi);
  copy(s.v_left(), hw.measured.v_left), copy(s.v_right(), hw.measured.v_right), copy(s.w_t(), hw.measured.w_t);
};

}  // namespace

WheelSpeeds to_core(const msg::WheelCommand& cmd) { return {cmd.v_left(), cmd.v_right(), cmd.w_t()}; }

msg::RobotState to_msg(const HardwareState& hw, double wheel_base, DriverStatus status, std::int64_t stamp_ns,
                       std::uint32_t seq, std::uint32_t last_command_seq) {
  msg::RobotState s = runtime::stamped_message<msg::RobotState>(hw, stamp_ns, seq, state_fields);
  s.v((hw.measured.v_left + hw.measured.v_right) / 2.0);
  s.w((hw.measured.v_right - hw.measured.v_left) / wheel_base);
  s.last_command_seq(last_command_seq);
  s.status(static_cast<msg::DriverStatus>(status));
  return s;
}

HardwareState to_core(const msg::RobotState& s) { return runtime::core_of<HardwareState>(s, state_fields); }

}  // namespace facetrack::base_tilt_driver

// The driver's messages and its core's structs, converted both ways in one place.
//
// WheelCommand (v_l, v_r m/s, w_t rad/s) -> WheelSpeeds.
// HardwareState (pose, measured speeds) + status <-> RobotState.
#pragma once

#include <cstdint>

#include "facetrack/base_tilt_driver/driver.h"
#include "facetrackPubSubTypes.h"

namespace facetrack::base_tilt_driver {

WheelSpeeds to_core(const msg::WheelCommand& cmd);
msg::RobotState to_msg(const HardwareState& hw, double wheel_base, DriverStatus status, std::int64_t stamp_ns,
                       std::uint32_t seq, std::uint32_t last_command_seq);
HardwareState to_core(const msg::RobotState& s);

}  // namespace facetrack::base_tilt_driver

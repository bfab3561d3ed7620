// The controller's messages and its core's structs, converted both ways in one place.
//
// FaceObservation (X_i px, capture time ns) + pose -> ControllerInput.
// ControllerOutput (u, X_e, B_i, SI, mode, V_h) <-> TrackingCommand.
// RobotState -> model::RobotPose (odometry z, x, θ and tilt φ).
#pragma once

#include <cstdint>

#include "facetrack/tracking_controller/controller.h"
#include "facetrackPubSubTypes.h"

namespace facetrack::tracking_controller {

ControllerInput to_core(const msg::FaceObservation& obs, const model::RobotPose& pose);
model::RobotPose pose_of(const msg::RobotState& s);
msg::TrackingCommand to_msg(const ControllerOutput& out, std::int64_t stamp_ns, std::uint32_t seq,
                            std::int64_t compute_ns);
ControllerOutput to_core(const msg::TrackingCommand& cmd);

}  // namespace facetrack::tracking_controller

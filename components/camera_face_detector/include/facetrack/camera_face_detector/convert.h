// The camera's messages and its core's structs, converted both ways in one place.
//
// FaceMeasurement (X_i px, box px, confidence, track id, face count) <-> FaceObservation.
// PersonSample (position m, velocity m/s, heading rad) -> PersonState.
// RobotState -> model::RobotPose.
#pragma once

#include <cstdint>

#include "facetrack/camera_face_detector/person.h"
#include "facetrack/camera_face_detector/source.h"
#include "facetrackPubSubTypes.h"

namespace facetrack::camera_face_detector {

msg::FaceObservation to_msg(const FaceMeasurement& m, std::int64_t stamp_ns, std::uint32_t seq);
FaceMeasurement to_core(const msg::FaceObservation& o);
msg::PersonState to_msg(const PersonSample& p, std::int64_t stamp_ns, std::uint32_t seq);
model::RobotPose pose_of(const msg::RobotState& s);

}  // namespace facetrack::camera_face_detector

// Topic names, one place. Every name is namespaced by the robot's name so that two robots on one
// DDS domain never cross-talk. docs/topics.md lists them with their QoS.
#pragma once

#include <string>

namespace facetrack::runtime {

struct TopicNames {
  std::string face_observation;   // FaceObservation: camera_face_detector -> tracking_controller
  std::string tracking_command;   // TrackingCommand: tracking_controller -> quantizer_robust_law
  std::string wheel_command;      // WheelCommand:    quantizer_robust_law -> base_tilt_driver
  std::string robot_state;        // RobotState:      base_tilt_driver -> everyone
  std::string person_state;       // PersonState:     simulator truth (sim camera source only)
  std::string component_status;   // ComponentStatus: every component
};

// "facetrack/<robot>/<topic>".
TopicNames topic_names(const std::string& robot);

// The name of a facetrack::msg::ControllerMode value, for logs and overlays.
const char* controller_mode_name(int mode);

// Robot names go into topic names: letters, digits and '_' only, 1 to 32 characters.
bool valid_robot_name(const std::string& robot);

}  // namespace facetrack::runtime

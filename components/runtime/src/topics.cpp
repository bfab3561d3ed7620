#include "facetrack/runtime/topics.h"

namespace facetrack::runtime {

TopicNames topic_names(const std::string& robot) {
  const std::string p = "facetrack/" + robot + "/";
  return {p + "face_observation", p + "tracking_command", p + "wheel_command",
          p + "robot_state",      p + "person_state",     p + "component_status"};
}

bool valid_robot_name(const std::string& robot) {
  if (robot.empty() || robot.size() > 32) return false;
  for (char c : robot) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_';
    if (!ok) return false;
  }
  return true;
}

}  // namespace facetrack::runtime

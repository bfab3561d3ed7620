#include "facetrack/runtime/topics.h"

namespace facetrack::runtime {

TopicNames topic_names(const std::string& robot) {
  const std::string p = "facetrack/" + robot + "/";
  return {p + "face_observation", p + "tracking_command", p + "wheel_command",
          p + "robot_state",      p + "person_state",     p + "component_status"};
}

const char* controller_mode_name(int mode) {
  static const char* names[] = {"STARTING", "TRACKING", "PID_FALLBACK",  "HOLD",    "SEARCH",
                                "STOPPED",  "NO_FACE",  "INVALID_INPUT", "SINGULAR"};
  return mode >= 0 && mode < static_cast<int>(sizeof(names) / sizeof(names[0])) ? names[mode] : "UNKNOWN";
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

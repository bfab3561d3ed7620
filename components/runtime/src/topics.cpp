#include "facetrack/runtime/topics.h"

#include <map>
#include <stdexcept>

namespace facetrack::runtime {

const std::vector<TopicInfo>& topic_table() {
  static const std::vector<TopicInfo> table = [] {
    std::vector<TopicInfo> rows;
    for_each_topic([&rows](const auto& sample) {
      using T = Topic<std::decay_t<decltype(sample)>>;
      typename T::PubSubType type;
      TopicInfo row{T::spec.suffix, type.getName(), T::spec.kind, T::spec.publisher, {}, {}, T::spec.view};
      for (const char* reader : T::spec.readers)
        if (reader != nullptr) row.readers.emplace_back(reader);
      T::fields(sample, [&row](const char* name, const auto&) { row.columns.emplace_back(name); });
      rows.push_back(row);
    });
    return rows;
  }();
  return table;
}

const std::vector<std::string>& pipeline_components() {
  static const std::vector<std::string> names{"camera_face_detector", "tracking_controller", "quantizer_robust_law",
                                              "base_tilt_driver"};
  return names;
}

const TopicInfo& topic_info(const std::string& suffix) {
  for (const auto& row : topic_table())
    if (row.suffix == suffix) return row;
  throw std::out_of_range("no topic '" + suffix + "' in the topic table");
}

const std::vector<std::string>& topics_read_by(const std::string& component) {
  static const std::map<std::string, std::vector<std::string>> reads = [] {
    std::map<std::string, std::vector<std::string>> m;
    for (const auto& name : pipeline_components()) m[name];
    for (const auto& row : topic_table())
      for (const auto& reader : row.readers) m[reader].push_back(row.suffix);
    return m;
  }();
  static const std::vector<std::string> none;
  const auto it = reads.find(component);
  return it == reads.end() ? none : it->second;
}

const char* topic_kind_name(TopicKind kind) {
  switch (kind) {
    case TopicKind::Command:
      return "command";
    case TopicKind::Observation:
      return "observation";
    case TopicKind::State:
      return "state";
    case TopicKind::Status:
      return "status";
  }
  return "unknown";
}

std::string topic_name(const std::string& robot, const std::string& suffix) {
  return "facetrack/" + robot + "/" + suffix;
}

const char* controller_mode_name(int mode) {
  static const char* names[] = {"STARTING", "TRACKING", "PID_FALLBACK", "HOLD",
                                "SEARCH",   "STOPPED",  "NO_FACE",      "INVALID_INPUT"};
  return mode >= 0 && mode < static_cast<int>(sizeof(names) / sizeof(names[0])) ? names[mode] : "UNKNOWN";
}

const char* component_state_name(int state) {
  switch (static_cast<msg::ComponentState>(state)) {
    case msg::COMPONENT_STARTING:
      return "STARTING";
    case msg::COMPONENT_RUNNING:
      return "RUNNING";
    case msg::COMPONENT_DONE:
      return "DONE";
    case msg::COMPONENT_FAULT:
      return "FAULT";
    case msg::COMPONENT_DEGRADED:
      return "DEGRADED";
  }
  return "UNKNOWN";
}

bool valid_robot_name(const std::string& robot) {
  if (robot.empty() || robot.size() > 32) return false;
  for (char c : robot) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
    if (!ok) return false;
  }
  return true;
}

}  // namespace facetrack::runtime

// The topic table, one place: each topic's name suffix, IDL type, QoS kind, publisher, readers,
// and its fields (for the CSV recorder, and for any tool that prints samples). Every name is namespaced by
// the robot's name, "facetrack/<robot>/<suffix>", so two robots on one DDS domain never
// cross-talk. docs/topics.md lists them with their QoS.
//
// A new topic: its struct in idl/facetrack.idl, a Topic<> specialisation here and its type in
// Topics, and the components that publish and read it. Everything else (the recorder, record,
// replay, the tools, each component's declared inputs, the DDS permissions, docs/topics.md's
// check) takes it from here.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "facetrackPubSubTypes.h"

namespace facetrack::runtime {

// Which QoS a topic uses (dds.cpp, docs/topics.md). In real time:
// - Command: reliable, keep-last 1, volatile, with a deadline and a liveliness lease: a late
//   driver never acts on an old command, and a silent writer is noticed;
// - Observation: best effort, keep-last 1: a lost frame is replaced by the next one;
// - State: reliable, keep-last 8, volatile;
// - Status: reliable, transient-local, keep-last 1: a late observer still sees every component.
// In lockstep every topic but Status is reliable, transient-local and keeps 32, so a participant
// that starts late still gets the first sample and a run cannot deadlock on discovery order.
enum class TopicKind { Command, Observation, State, Status };

// "command", "observation", "state" or "status".
const char* topic_kind_name(TopicKind kind);

// Every component publishes its ComponentStatus.
inline constexpr const char* kEveryComponent = "every component";

// A topic's name suffix, QoS kind, publishing component, and the pipeline components that read it
// (some only in some configs), at most kMaxReaders, the rest nullptr. A component may read only
// the topics that name it (Component::input), and its DDS permissions are written from them.
inline constexpr std::size_t kMaxReaders = 3;
// How a live viewer (`facetrack bridge`) gets a topic:
// - Tap: the writing process hands it the newest sample at bridge.rate, from a thread of its own
//   in the DDS partition kViewPartition (view_tap.h), so a 30 Hz writer never delivers to the
//   viewer on the control path;
// - Direct: the viewer reads the topic itself (the status, and the image, which are written off
//   the control path at their own low rate).
enum class ViewPath { Tap, Direct };

struct TopicSpec {
  const char* suffix;
  TopicKind kind;
  const char* publisher;
  const char* readers[kMaxReaders];
  ViewPath view = ViewPath::Tap;
};
template <class PubSub>
struct TopicOf {
  using PubSubType = PubSub;
};

// Traits of one topic's message type: `spec`, the PubSubType, and fields(sample, visit), which
// calls visit(name, value) for every column, in order; nested structs and arrays are flattened
// (box_left, b11 ... b33).
template <class Msg>
struct Topic;

template <>
struct Topic<msg::FaceObservation> : TopicOf<msg::FaceObservationPubSubType> {
  static constexpr TopicSpec spec{
      "face_observation", TopicKind::Observation, "camera_face_detector", {"tracking_controller"}};
  template <class V>
  static void fields(const msg::FaceObservation& s, V&& v) {
    v("stamp_ns", s.stamp_ns()), v("seq", s.seq()), v("detected", s.detected());
    v("x_i", s.x_i()), v("y_i", s.y_i()), v("d_x", s.d_x());
    v("box_left", s.box().left()), v("box_top", s.box().top());
    v("box_width", s.box().width()), v("box_height", s.box().height());
    v("confidence", s.confidence()), v("track_id", s.track_id()), v("face_count", s.face_count());
  }
};

template <>
struct Topic<msg::TrackingCommand> : TopicOf<msg::TrackingCommandPubSubType> {
  static constexpr TopicSpec spec{"tracking_command",
                                  TopicKind::Command,
                                  "tracking_controller",
                                  {"quantizer_robust_law", "camera_face_detector"}};  // the camera: its overlay
  template <class V>
  static void fields(const msg::TrackingCommand& s, V&& v) {
    static const char* const b_names[9] = {"b11", "b12", "b13", "b21", "b22", "b23", "b31", "b32", "b33"};
    static const char* const vh_names[3] = {"v_head_x", "v_head_y", "v_head_z"};
    static const char* const vs_names[3] = {"v_head_std_x", "v_head_std_y", "v_head_std_z"};
    v("stamp_ns", s.stamp_ns()), v("seq", s.seq()), v("compute_ns", s.compute_ns());
    v("v", s.v()), v("w", s.w()), v("w_t", s.w_t());
    v("x_e", s.x_e()), v("y_e", s.y_e()), v("d_e", s.d_e());
    for (std::size_t i = 0; i < 9; ++i) v(b_names[i], s.b_i()[i]);
    v("si", s.si()), v("mode", s.mode());
    for (std::size_t i = 0; i < 3; ++i) v(vh_names[i], s.v_head()[i]);
    for (std::size_t i = 0; i < 3; ++i) v(vs_names[i], s.v_head_std()[i]);
  }
};

template <>
struct Topic<msg::WheelCommand> : TopicOf<msg::WheelCommandPubSubType> {
  static constexpr TopicSpec spec{"wheel_command", TopicKind::Command, "quantizer_robust_law", {"base_tilt_driver"}};
  template <class V>
  static void fields(const msg::WheelCommand& s, V&& v) {
    v("stamp_ns", s.stamp_ns()), v("seq", s.seq());
    v("v_left", s.v_left()), v("v_right", s.v_right()), v("w_t", s.w_t());
    v("left_steps", s.left_steps()), v("right_steps", s.right_steps()), v("tilt_steps", s.tilt_steps());
    v("v_left_ideal", s.v_left_ideal()), v("v_right_ideal", s.v_right_ideal()), v("w_t_ideal", s.w_t_ideal());
    v("delta_f_before", s.delta_f_before()), v("delta_f_after", s.delta_f_after()), v("lyapunov", s.lyapunov());
    v("robust_branches", s.robust_branches()), v("reason", s.reason());
  }
};

template <>
struct Topic<msg::RobotState> : TopicOf<msg::RobotStatePubSubType> {
  static constexpr TopicSpec spec{"robot_state",
                                  TopicKind::State,
                                  "base_tilt_driver",
                                  {"tracking_controller", "camera_face_detector"}};  // the camera: sim and render
  template <class V>
  static void fields(const msg::RobotState& s, V&& v) {
    v("stamp_ns", s.stamp_ns()), v("seq", s.seq()), v("z", s.z()), v("x", s.x()), v("theta", s.theta());
    v("phi", s.phi());
    v("v", s.v()), v("w", s.w()), v("w_t", s.w_t()), v("v_left", s.v_left()), v("v_right", s.v_right());
    v("last_command_seq", s.last_command_seq()), v("status", s.status());
  }
};

template <>
struct Topic<msg::PersonState> : TopicOf<msg::PersonStatePubSubType> {
  static constexpr TopicSpec spec{"person_state",
                                  TopicKind::State,
                                  "camera_face_detector",    // sim and render sources only
                                  {"tracking_controller"}};  // velocity_source: truth
  template <class V>
  static void fields(const msg::PersonState& s, V&& v) {
    v("stamp_ns", s.stamp_ns()), v("seq", s.seq());
    v("x", s.x()), v("y", s.y()), v("z", s.z());
    v("v_x", s.v_x()), v("v_y", s.v_y()), v("v_z", s.v_z()), v("heading", s.heading());
  }
};

template <>
struct Topic<msg::ComponentStatus> : TopicOf<msg::ComponentStatusPubSubType> {
  static constexpr TopicSpec spec{
      "component_status", TopicKind::Status, kEveryComponent, {}, ViewPath::Direct};  // tools only
  template <class V>
  static void fields(const msg::ComponentStatus& s, V&& v) {
    v("stamp_ns", s.stamp_ns()), v("name", s.name().c_str()), v("state", s.state());
    v("samples_in", s.samples_in()), v("samples_out", s.samples_out()), v("samples_dropped", s.samples_dropped());
    v("warnings", s.warnings()), v("device_errors", s.device_errors()), v("last_error", s.last_error());
  }
};

// The camera's view for an operator (Foxglove's Image panel, `facetrack bridge`'s page): the frame
// with its overlay, JPEG, at `image_rate`. Observation QoS: a lost image is replaced by the next.
template <>
struct Topic<foxglove::CompressedImage> : TopicOf<foxglove::CompressedImagePubSubType> {
  static constexpr TopicSpec spec{
      "camera_image", TopicKind::Observation, "camera_face_detector", {}, ViewPath::Direct};  // tools only
  static std::int64_t stamp_ns(const foxglove::CompressedImage& s) {
    return static_cast<std::int64_t>(s.timestamp().sec()) * 1000000000 + s.timestamp().nsec();
  }
  template <class V>
  static void fields(const foxglove::CompressedImage& s, V&& v) {
    // The bytes are no CSV's: their count stands for them.
    v("stamp_ns", stamp_ns(s)), v("frame_id", s.frame_id()), v("format", s.format());
    v("bytes", static_cast<std::uint64_t>(s.data().size()));
  }
};

// Every topic's message type, in table order: the one list the table, the recorder, record,
// replay and the tools walk.
template <class... Msgs>
struct TopicList {
  // Applies `f` to a default sample of each type: f(const Msg&).
  template <class F>
  static void for_each(F&& f) {
    (f(Msgs{}), ...);
  }
};
using Topics = TopicList<msg::FaceObservation, msg::TrackingCommand, msg::WheelCommand, msg::RobotState,
                         msg::PersonState, msg::ComponentStatus, foxglove::CompressedImage>;

template <class F>
void for_each_topic(F&& f) {
  Topics::for_each(std::forward<F>(f));
}

// One row of the table, for tools and docs.
struct TopicInfo {
  std::string suffix;
  std::string type;  // the IDL type name, "facetrack::msg::WheelCommand"
  TopicKind kind;
  std::string publisher;
  std::vector<std::string> readers;  // pipeline components; tools read every topic
  std::vector<std::string> columns;
  ViewPath view = ViewPath::Tap;
};
const std::vector<TopicInfo>& topic_table();
// The row of `suffix`; throws std::out_of_range for a topic not in the table.
const TopicInfo& topic_info(const std::string& suffix);

// The suffixes of the topics whose readers name `component`, in table order; empty for any other
// name. Its inputs are checked against it (Component::input), and its DDS permissions are written
// from it with the table's publishers (facetrack keystore permissions).
const std::vector<std::string>& topics_read_by(const std::string& component);
// The four pipeline components, in pipeline order.
const std::vector<std::string>& pipeline_components();

// "facetrack/<robot>/<suffix>".
std::string topic_name(const std::string& robot, const std::string& suffix);

// The name of a facetrack::msg::ControllerMode value, for logs and overlays.
const char* controller_mode_name(int mode);
// The name of a facetrack::msg::ComponentState value (RUNNING, DEGRADED, ...), for tools.
const char* component_state_name(int state);

// Robot names go into topic names: letters, digits and '_' only, 1 to 32 characters.
bool valid_robot_name(const std::string& robot);

}  // namespace facetrack::runtime

#include "facetrack/camera_face_detector/convert.h"

#include "facetrack/runtime/convert.h"

namespace facetrack::camera_face_detector {

namespace {

// Every field a FaceObservation carries of a measurement, both ways.
constexpr auto observation_fields = [](auto& o, auto& m, auto copy) {
  copy(o.detected(), m.detected), copy(o.x_i(), m.x_i.x()), copy(o.y_i(), m.x_i.y()), copy(o.d_x(), m.x_i.z());
  copy(o.box().left(), m.left), copy(o.box().top(), m.top);
  copy(o.box().width(), m.width), copy(o.box().height(), m.height);
  copy(o.confidence(), m.confidence), copy(o.track_id(), m.track_id), copy(o.face_count(), m.face_count);
};

}  // namespace

msg::FaceObservation to_msg(const FaceMeasurement& m, std::int64_t stamp_ns, std::uint32_t seq) {
  return runtime::stamped_message<msg::FaceObservation>(m, stamp_ns, seq, observation_fields);
}

FaceMeasurement to_core(const msg::FaceObservation& o) {
  return runtime::core_of<FaceMeasurement>(o, observation_fields);
}

msg::PersonState to_msg(const PersonSample& p, std::int64_t stamp_ns, std::uint32_t seq) {
  msg::PersonState ps;
  ps.stamp_ns(stamp_ns);
  ps.seq(seq);
  ps.x(p.position.x()), ps.y(p.position.y()), ps.z(p.position.z());
  ps.v_x(p.velocity.x()), ps.v_y(p.velocity.y()), ps.v_z(p.velocity.z());
  ps.heading(p.heading);
  return ps;
}

model::RobotPose pose_of(const msg::RobotState& s) { return {s.z(), s.x(), s.theta(), s.phi()}; }

}  // namespace facetrack::camera_face_detector

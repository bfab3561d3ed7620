#include "facetrack/camera_face_detector/convert.h"

namespace facetrack::camera_face_detector {

msg::FaceObservation to_msg(const FaceMeasurement& m, std::int64_t stamp_ns, std::uint32_t seq) {
  msg::FaceObservation o;
  o.stamp_ns(stamp_ns);
  o.seq(seq);
  o.detected(m.detected);
  o.x_i(m.x_i.x());
  o.y_i(m.x_i.y());
  o.d_x(m.x_i.z());
  o.box().left(m.left);
  o.box().top(m.top);
  o.box().width(m.width);
  o.box().height(m.height);
  o.confidence(m.confidence);
  o.track_id(m.track_id);
  o.face_count(m.face_count);
  return o;
}

FaceMeasurement to_core(const msg::FaceObservation& o) {
  FaceMeasurement m;
  m.detected = o.detected();
  m.x_i << o.x_i(), o.y_i(), o.d_x();
  m.left = o.box().left();
  m.top = o.box().top();
  m.width = o.box().width();
  m.height = o.box().height();
  m.confidence = o.confidence();
  m.track_id = o.track_id();
  m.face_count = o.face_count();
  return m;
}

msg::PersonState to_msg(const PersonSample& p, std::int64_t stamp_ns, std::uint32_t seq) {
  msg::PersonState ps;
  ps.stamp_ns(stamp_ns);
  ps.seq(seq);
  ps.x(p.position.x());
  ps.y(p.position.y());
  ps.z(p.position.z());
  ps.v_x(p.velocity.x());
  ps.v_y(p.velocity.y());
  ps.v_z(p.velocity.z());
  ps.heading(p.heading);
  return ps;
}

model::RobotPose pose_of(const msg::RobotState& s) { return {s.z(), s.x(), s.theta(), s.phi()}; }

}  // namespace facetrack::camera_face_detector

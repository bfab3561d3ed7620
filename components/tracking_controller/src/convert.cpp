#include "facetrack/tracking_controller/convert.h"

namespace facetrack::tracking_controller {

static_assert(static_cast<int>(Mode::Tracking) == msg::CONTROLLER_TRACKING);
static_assert(static_cast<int>(Mode::NoFace) == msg::CONTROLLER_NO_FACE);
static_assert(static_cast<int>(Mode::InvalidInput) == msg::CONTROLLER_INVALID_INPUT);

ControllerInput to_core(const msg::FaceObservation& obs, const model::RobotPose& pose) {
  ControllerInput in;
  in.stamp_ns = obs.stamp_ns();
  in.detected = obs.detected();
  in.x_i << obs.x_i(), obs.y_i(), obs.d_x();
  in.pose = pose;
  return in;
}

model::RobotPose pose_of(const msg::RobotState& s) { return {s.z(), s.x(), s.theta(), s.phi()}; }

msg::TrackingCommand to_msg(const ControllerOutput& out, std::int64_t stamp_ns, std::uint32_t seq,
                            std::int64_t compute_ns) {
  msg::TrackingCommand cmd;
  cmd.stamp_ns(stamp_ns);
  cmd.seq(seq);
  cmd.compute_ns(compute_ns);
  cmd.v(out.u.x());
  cmd.w(out.u.y());
  cmd.w_t(out.u.z());
  cmd.x_e(out.x_e.x());
  cmd.y_e(out.x_e.y());
  cmd.d_e(out.x_e.z());
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) cmd.b_i()[static_cast<std::size_t>(3 * r + c)] = out.b(r, c);
  cmd.si(out.si);
  cmd.mode(static_cast<msg::ControllerMode>(out.mode));
  for (std::size_t j = 0; j < 3; ++j) {
    cmd.v_head()[j] = out.v_head[static_cast<Eigen::Index>(j)];
    cmd.v_head_std()[j] = out.v_head_std[static_cast<Eigen::Index>(j)];
  }
  return cmd;
}

ControllerOutput to_core(const msg::TrackingCommand& cmd) {
  ControllerOutput out;
  out.u << cmd.v(), cmd.w(), cmd.w_t();
  out.x_e << cmd.x_e(), cmd.y_e(), cmd.d_e();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out.b(r, c) = cmd.b_i()[static_cast<std::size_t>(3 * r + c)];
  out.si = cmd.si();
  out.mode = static_cast<Mode>(cmd.mode());
  for (std::size_t j = 0; j < 3; ++j) {
    out.v_head[static_cast<Eigen::Index>(j)] = cmd.v_head()[j];
    out.v_head_std[static_cast<Eigen::Index>(j)] = cmd.v_head_std()[j];
  }
  return out;
}

}  // namespace facetrack::tracking_controller

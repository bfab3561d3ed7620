#include "facetrack/tracking_controller/convert.h"

#include "facetrack/runtime/convert.h"

namespace facetrack::tracking_controller {

static_assert(static_cast<int>(Mode::Tracking) == msg::CONTROLLER_TRACKING);
static_assert(static_cast<int>(Mode::NoFace) == msg::CONTROLLER_NO_FACE);
static_assert(static_cast<int>(Mode::InvalidInput) == msg::CONTROLLER_INVALID_INPUT);

namespace {

// Every field a TrackingCommand carries of the controller's output, both ways; B_i row-major.
constexpr auto command_fields = [](auto& cmd, auto& out, auto copy) {
  copy(cmd.v(), out.u.x()), copy(cmd.w(), out.u.y()), copy(cmd.w_t(), out.u.z());
  copy(cmd.x_e(), out.x_e.x()), copy(cmd.y_e(), out.x_e.y()), copy(cmd.d_e(), out.x_e.z());
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) copy(cmd.b_i()[static_cast<std::size_t>(3 * r + c)], out.b(r, c));
  copy(cmd.si(), out.si), copy(cmd.mode(), out.mode);
  for (std::size_t j = 0; j < 3; ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    copy(cmd.v_head()[j], out.v_head[i]), copy(cmd.v_head_std()[j], out.v_head_std[i]);
  }
};

}  // namespace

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
  msg::TrackingCommand cmd = runtime::stamped_message<msg::TrackingCommand>(out, stamp_ns, seq, command_fields);
  cmd.compute_ns(compute_ns);
  return cmd;
}

ControllerOutput to_core(const msg::TrackingCommand& cmd) {
  return runtime::core_of<ControllerOutput>(cmd, command_fields);
}

}  // namespace facetrack::tracking_controller

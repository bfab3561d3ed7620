#include "facetrack/base_tilt_driver/hardware.h"

namespace facetrack::base_tilt_driver {

SimBaseTilt::SimBaseTilt(double wheel_base, const model::RobotPose& initial)
    : wheel_base_(wheel_base), pose_(initial) {}

void SimBaseTilt::advance_to(std::int64_t now_ns) {
  if (t_ns_ >= 0 && now_ns > t_ns_) {
    const double dt = static_cast<double>(now_ns - t_ns_) * 1e-9;
    const double v = (command_.v_left + command_.v_right) / 2.0;
    const double w = (command_.v_right - command_.v_left) / wheel_base_;
    pose_ = model::integrate(pose_, v, w, command_.w_t, dt);
  }
  if (now_ns > t_ns_) t_ns_ = now_ns;
}

HwStatus SimBaseTilt::read(std::int64_t now_ns, HardwareState& state) {
  advance_to(now_ns);
  state.pose = pose_;
  state.measured = command_;
  return HwStatus::Ok;
}

HwStatus SimBaseTilt::write(std::int64_t now_ns, const WheelSpeeds& command) {
  advance_to(now_ns);
  command_ = command;
  return HwStatus::Ok;
}

HwStatus SimBaseTilt::deactivate() {
  command_ = WheelSpeeds{};
  return HwStatus::Ok;
}

}  // namespace facetrack::base_tilt_driver

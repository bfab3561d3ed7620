#include "facetrack/base_tilt_driver/robot_hardware.h"

namespace facetrack::base_tilt_driver {

RobotHardware::RobotHardware(const DriverConfig& config)
    : config_(config), sim_(config.wheel_base, config.initial_pose), phi_(config.initial_pose.phi) {}

HwStatus RobotHardware::configure() {
  if (config_.base == "create2") {
    auto base = std::make_unique<Create2Base>(config_.create2);
    base->configure();
    create2_ = std::move(base);
  }
  if (config_.tilt == "dynamixel") {
    auto tilt = std::make_unique<DynamixelTilt>(config_.dynamixel);
    tilt->configure();
    dynamixel_ = std::move(tilt);
  }
  safety_.clear();
  return HwStatus::Ok;
}

HwStatus RobotHardware::deactivate() {
  sim_.deactivate();
  if (create2_) create2_->deactivate();
  if (dynamixel_) dynamixel_->deactivate();
  return HwStatus::Ok;
}

std::string RobotHardware::describe() const {
  std::string base = config_.base == "create2" ? "Create 2 on " + config_.create2.port : "sim base";
  std::string tilt = config_.tilt == "dynamixel" ? "Dynamixel on " + config_.dynamixel.port : "sim tilt";
  return base + " + " + tilt;
}

std::uint64_t RobotHardware::device_errors() const {
  std::uint64_t n = 0;
  if (create2_) n += create2_->checksum_errors() + create2_->garbage_bytes();
  if (dynamixel_) n += dynamixel_->crc_errors() + dynamixel_->garbage_bytes();
  return n;
}

HwStatus RobotHardware::read(std::int64_t now_ns, HardwareState& state) {
  sim_.read(now_ns, state);  // the sim parts, and the commanded speeds
  if (create2_) {
    BaseReading r;
    if (!create2_->read(r)) return HwStatus::Error;
    state.pose.z = r.pose.z;
    state.pose.x = r.pose.x;
    state.pose.theta = r.pose.theta;
    state.measured.v_left = r.v_left;
    state.measured.v_right = r.v_right;
    safety_ = r.safety_stop ? r.event : "";
  }
  if (dynamixel_) {
    double w_t = 0.0;
    if (!dynamixel_->read(phi_, w_t)) return HwStatus::Error;
    state.pose.phi = phi_;
    state.measured.w_t = w_t;
  }
  return safety_.empty() ? HwStatus::Ok : HwStatus::Error;
}

HwStatus RobotHardware::write(std::int64_t now_ns, const WheelSpeeds& command) {
  sim_.write(now_ns, command);
  bool ok = true;
  if (create2_) ok = create2_->write(command.v_left, command.v_right);
  if (dynamixel_) ok = dynamixel_->write(command.w_t, phi_) && ok;
  return ok ? HwStatus::Ok : HwStatus::Error;
}

}  // namespace facetrack::base_tilt_driver

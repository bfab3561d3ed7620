// The base-and-tilt hardware behind one interface, with a lifecycle after ros2_control's hardware
// components: configure, activate, deactivate, and read/write returning a status.
//
// Inputs (write): wheel speeds v_l, v_r in m/s and the tilt rate w_t in rad/s.
// Outputs (read): odometry pose (z, x, θ) in m and rad, tilt φ in rad, measured speeds.
// Backends: sim (here); create2 and dynamixel come with the hardware issue.
#pragma once

#include <cstdint>
#include <string>

#include "facetrack/model/geometry.h"

namespace facetrack::base_tilt_driver {

enum class HwStatus { Ok, Error };

struct WheelSpeeds {
  double v_left = 0.0;   // m/s
  double v_right = 0.0;  // m/s
  double w_t = 0.0;      // rad/s
};

struct HardwareState {
  model::RobotPose pose;  // odometry and tilt
  WheelSpeeds measured;
};

class BaseTiltHardware {
 public:
  virtual ~BaseTiltHardware() = default;
  virtual HwStatus configure() = 0;
  virtual HwStatus activate() = 0;
  // Must leave the hardware stopped.
  virtual HwStatus deactivate() = 0;
  // Reads the state at `now_ns` (the run's clock).
  virtual HwStatus read(std::int64_t now_ns, HardwareState& state) = 0;
  virtual HwStatus write(std::int64_t now_ns, const WheelSpeeds& command) = 0;
  virtual std::string describe() const = 0;
};

// Integrates the kinematics (1) exactly between calls: the command written at t holds until the
// next write, as on a real base.
class SimBaseTilt : public BaseTiltHardware {
 public:
  SimBaseTilt(double wheel_base, const model::RobotPose& initial);
  HwStatus configure() override { return HwStatus::Ok; }
  HwStatus activate() override { return HwStatus::Ok; }
  HwStatus deactivate() override;
  HwStatus read(std::int64_t now_ns, HardwareState& state) override;
  HwStatus write(std::int64_t now_ns, const WheelSpeeds& command) override;
  std::string describe() const override { return "sim"; }

 private:
  void advance_to(std::int64_t now_ns);

  double wheel_base_;
  model::RobotPose pose_;
  WheelSpeeds command_;
  std::int64_t t_ns_ = -1;
};

}  // namespace facetrack::base_tilt_driver

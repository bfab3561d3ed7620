// A robot made of one base backend and one tilt backend, chosen in config: the base is sim or a
// Create 2, the tilt is sim or a Dynamixel servo. Sim parts integrate the kinematics (1).
//
// Inputs (write): wheel speeds (m/s) and tilt rate (rad/s).
// Outputs (read): odometry, tilt, measured speeds, and why the hardware stopped, if it did.
// A device that has gone (unplugged, silent) makes read() return Error; configure() again
// reconnects it, and throws SerialError (one line, port and device) while it is still absent.
#pragma once

#include <memory>
#include <string>

#include "facetrack/base_tilt_driver/driver.h"

namespace facetrack::base_tilt_driver {

class RobotHardware : public BaseTiltHardware {
 public:
  explicit RobotHardware(const DriverConfig& config);
  HwStatus configure() override;  // throws SerialError
  HwStatus activate() override { return HwStatus::Ok; }
  HwStatus deactivate() override;
  HwStatus read(std::int64_t now_ns, HardwareState& state) override;
  HwStatus write(std::int64_t now_ns, const WheelSpeeds& command) override;
  std::string describe() const override;
  // A base safety event (bump, wheel drop, mode fell to Passive), or "" when there is none.
  const std::string& safety_event() const { return safety_; }
  std::uint64_t device_errors() const;
  bool real() const { return create2_ || dynamixel_; }

 private:
  DriverConfig config_;
  SimBaseTilt sim_;
  std::unique_ptr<Create2Base> create2_;
  std::unique_ptr<DynamixelTilt> dynamixel_;
  double phi_ = 0.0;
  std::string safety_;
};

}  // namespace facetrack::base_tilt_driver

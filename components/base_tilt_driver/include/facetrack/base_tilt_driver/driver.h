// The driver's DDS-free core: the command watchdog in front of the hardware.
//
// Inputs:  wheel commands (m/s, rad/s) with their time, and the current time, in ns on the run's
//          clock.
// Outputs: the state read from the hardware and the driver status.
//
// The watchdog exists because a base such as the Create 2 keeps its last command forever: when no
// command has arrived for command_timeout, the driver writes zero speeds itself and says so.
#pragma once

#include <cstdint>

#include "facetrack/base_tilt_driver/hardware.h"

namespace facetrack::base_tilt_driver {

struct DriverConfig {
  std::string backend = "sim";
  double rate = 50.0;             // Hz, RobotState rate in real time
  double command_timeout = 0.3;   // s
  double wheel_base = 0.40;       // m, D
  model::RobotPose initial_pose;  // sim backend: start pose and tilt
};

// Values match facetrack::msg::DriverStatus.
enum class DriverStatus { Ok = 0, WatchdogStop = 1, Fault = 2, Idle = 3 };

class DriverCore {
 public:
  DriverCore(const DriverConfig& config, BaseTiltHardware& hardware);

  // A fresh command at `now_ns`; it is written to the hardware at once.
  void command(std::int64_t now_ns, const WheelSpeeds& speeds);
  // Reads the hardware at `now_ns` and applies the watchdog. Returns the status.
  DriverStatus update(std::int64_t now_ns, HardwareState& state);
  // Zero speeds, then deactivate.
  void shutdown(std::int64_t now_ns);
  DriverStatus status() const { return status_; }

 private:
  void write(std::int64_t now_ns, const WheelSpeeds& speeds);

  std::int64_t timeout_ns_;
  BaseTiltHardware& hardware_;
  std::int64_t last_command_ns_ = 0;
  bool have_command_ = false;
  DriverStatus status_ = DriverStatus::Idle;
};

}  // namespace facetrack::base_tilt_driver

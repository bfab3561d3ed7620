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

#include "facetrack/base_tilt_driver/create2_base.h"
#include "facetrack/base_tilt_driver/dynamixel_tilt.h"
#include "facetrack/base_tilt_driver/hardware.h"

namespace facetrack::base_tilt_driver {

struct DriverConfig {
  std::string base = "sim";       // sim | create2
  std::string tilt = "sim";       // sim | dynamixel
  double rate = 50.0;             // Hz, RobotState rate in real time
  double command_timeout = 0.3;   // s
  double reconnect_period = 0.5;  // s between attempts to reopen a device that has gone
  double wheel_base = 0.40;       // m, D
  model::RobotPose initial_pose;  // sim parts: start pose and tilt
  Create2Config create2;
  DynamixelConfig dynamixel;
  double max_wheel_speed = 0.5;   // m/s: the Create 2's limit, and the sim's
  double max_tilt_rate = 2.0;     // rad/s
  double wheel_step = 0.01;       // m/s per device step, published for the quantizer (ε_l, ε_r)
  double tilt_step = 0.028;       // rad/s per device step (ε_t)
};

// Create 2: Drive Direct takes 1 mm/s units, but the spec warns its speed controller realises
// wheel speeds only "in steps of about 28.5 mm/s".
constexpr double kCreate2CommandStep = 0.001;    // m/s
constexpr double kCreate2EffectiveStep = 0.0285; // m/s

// Values match facetrack::msg::DriverStatus.
enum class DriverStatus { Ok = 0, WatchdogStop = 1, Fault = 2, Idle = 3 };

class DriverCore {
 public:
  // Configures and activates the hardware; throws what configure() throws (SerialError).
  DriverCore(const DriverConfig& config, BaseTiltHardware& hardware);

  // A fresh command at `now_ns`, clamped to the device limits and written to the hardware at once.
  // True when it had to be clamped.
  bool command(std::int64_t now_ns, const WheelSpeeds& speeds);
  // Reads the hardware at `now_ns` and applies the watchdog. Returns the status.
  DriverStatus update(std::int64_t now_ns, HardwareState& state);
  // Zero speeds, then deactivate.
  void shutdown(std::int64_t now_ns);
  // After a fault has been cleared (device reconnected): idle, with no command in force.
  void reset();
  DriverStatus status() const { return status_; }

 private:
  void write(std::int64_t now_ns, const WheelSpeeds& speeds);

  std::int64_t timeout_ns_;
  double max_wheel_, max_tilt_;
  BaseTiltHardware& hardware_;
  std::int64_t last_command_ns_ = 0;
  bool have_command_ = false;
  DriverStatus status_ = DriverStatus::Idle;
};

}  // namespace facetrack::base_tilt_driver

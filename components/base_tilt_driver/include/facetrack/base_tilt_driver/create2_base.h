// The create2 base backend: an iRobot Create 2 on a serial port, through the Open Interface.
//
// Inputs:  wheel speeds v_l, v_r in m/s (sent as Drive Direct in 1 mm/s units, ±0.5 m/s).
// Outputs: odometry (z, x, θ) from encoders 43/44, the OI mode, and safety events (bump, wheel
//          drop, mode falling to Passive), which stop the base.
//
// configure: Start, then Safe (Full only when asked), a zero Drive Direct (the robot may still be
// driving on a command from before a lost link), then the sensor stream, and waits for the first
// frame. deactivate: zero speeds, then Stop. The robot keeps its last command forever, so
// the driver's watchdog, not this class, decides when to send zeros.
#pragma once

#include <chrono>
#include <memory>
#include <string>

#include "facetrack/base_tilt_driver/create2.h"
#include "facetrack/base_tilt_driver/hardware.h"
#include "facetrack/base_tilt_driver/serial.h"

namespace facetrack::base_tilt_driver {

struct Create2Config {
  std::string port = "/dev/ttyUSB0";
  int baud = 115200;
  bool full_mode = false;  // Full disables the robot's own cliff and wheel-drop protection
  double wheel_base = create2::kWheelBase;
  int first_frame_timeout_ms = 1000;
  bool effective_steps = false;  // ε = 28.5 mm/s (the speed controller's real steps) instead of 1 mm/s
};

// Its keys: components.base_tilt_driver.create2.* (the wheel base comes from the deployment).
inline void declare(config::Fields& f, Create2Config& c) {
  f.field("port", c.port, "", {}, "the serial port");
  f.field("baud", c.baud, "baud", config::positive(), "");
  f.field("full_mode", c.full_mode, "", {}, "Full disables the robot's own cliff and wheel-drop protection");
  f.field("effective_steps", c.effective_steps, "", {},
          "ε = 28.5 mm/s (the speed controller's real steps) instead of 1 mm/s");
}

// Drive Direct takes 1 mm/s units, but the spec warns its speed controller realises wheel speeds
// only "in steps of about 28.5 mm/s".
constexpr double kCreate2CommandStep = 0.001;     // m/s
constexpr double kCreate2EffectiveStep = 0.0285;  // m/s
constexpr double kCreate2MaxSpeed = 0.5;          // m/s per wheel (Drive Direct's ±500 mm/s)

DeviceLimits limits_of(const Create2Config& c);
Create2Config in_context(Create2Config c, const BackendContext& ctx);

class Create2Base : public BaseBackend {
 public:
  explicit Create2Base(const Create2Config& config);
  // Opens the port and brings the robot into Safe (or Full) mode with its stream running.
  // Throws SerialError naming the port and the device.
  void configure() override;
  // Drains the stream; false when the device has gone (unplugged).
  bool read(std::int64_t now_ns, BaseReading& out) override;
  // Drive Direct; zero is sent instead while a safety event holds. False when the device has gone.
  bool write(std::int64_t now_ns, double v_left, double v_right) override;
  // Zero speeds, then Stop; never throws.
  void deactivate() override;
  std::string describe() const override { return "Create 2 on " + config_.port; }
  std::uint64_t device_errors() const override { return checksum_errors() + garbage_bytes(); }
  std::uint64_t frames() const { return parser_.frames(); }
  std::uint64_t checksum_errors() const { return parser_.checksum_errors(); }
  std::uint64_t garbage_bytes() const { return parser_.garbage_bytes(); }

 private:
  void on_frame(const create2::SensorFrame& f);
  void send(const std::uint8_t* data, std::size_t n);

  Create2Config config_;
  std::unique_ptr<SerialPort> port_;
  create2::StreamParser parser_;
  create2::Odometry odometry_;
  BaseReading state_;
  bool have_frame_ = false;
  bool have_counts_ = false;
  std::uint16_t last_left_ = 0, last_right_ = 0;
  std::chrono::steady_clock::time_point last_counts_at_{};
};

}  // namespace facetrack::base_tilt_driver

// The dynamixel tilt backend: an X-series servo (XM430/XL430) in velocity mode over Protocol 2.0.
//
// Inputs:  the tilt rate w_t in rad/s (sent as Goal Velocity in 0.229 rpm = 0.02398 rad/s units).
// Outputs: the tilt angle φ in rad from Present Position (4096 pulses per turn, minus a configured
//          zero offset) and the tilt rate from Present Velocity, read every cycle.
//
// configure: Ping, torque off, Operating Mode 1 (velocity), Bus Watchdog armed (the servo stops by
// itself if the host dies), torque on. The tilt-angle limit is enforced here, in software.
#pragma once

#include <memory>
#include <string>

#include "facetrack/base_tilt_driver/dynamixel.h"
#include "facetrack/base_tilt_driver/hardware.h"
#include "facetrack/base_tilt_driver/serial.h"

namespace facetrack::base_tilt_driver {

struct DynamixelConfig {
  std::string port = "/dev/ttyUSB1";
  int baud = 57600;
  int id = 1;
  double zero_offset = 3.14159265358979323846;  // rad: Present Position 2048 is level
  double tilt_min = -0.6, tilt_max = 1.2;       // rad: the mechanism's range (BackendContext)
  int watchdog_ms = 100;                        // Bus Watchdog, in 20 ms steps
  int response_timeout_ms = 50;
};

// Its keys: components.base_tilt_driver.dynamixel.* (the tilt range comes from the deployment).
inline void declare(config::Fields& f, DynamixelConfig& c) {
  f.field("port", c.port, "", {}, "the serial port");
  f.field("baud", c.baud, "baud", config::positive(), "");
  f.field("id", c.id, "", config::in_range(0, 252), "the servo's ID");
  f.field("zero_offset", c.zero_offset, "rad", {}, "Present Position at level tilt (2048 pulses = π)");
  f.field("watchdog_ms", c.watchdog_ms, "ms", config::in_range(20, 2540),
          "Bus Watchdog: the servo stops by itself this long after the host");
}

class DynamixelTilt;
DeviceLimits limits_of(const DynamixelConfig& c);
DynamixelConfig in_context(DynamixelConfig c, const BackendContext& ctx);

class DynamixelTilt : public TiltBackend {
 public:
  explicit DynamixelTilt(const DynamixelConfig& config);
  // Throws SerialError naming the port and the servo (no answer to Ping, an error status).
  void configure() override;
  // Present Position and Velocity; false when the servo has gone (unplugged or silent).
  bool read(std::int64_t now_ns, double& phi, double& w_t) override;
  // Goal Velocity, held at zero past the tilt limits in the direction of travel.
  bool write(std::int64_t now_ns, double w_t, double phi) override;
  void deactivate() override;
  std::string describe() const override { return "Dynamixel on " + config_.port; }
  std::uint64_t device_errors() const override { return crc_errors() + garbage_bytes(); }
  std::uint64_t crc_errors() const { return parser_.crc_errors(); }
  std::uint64_t garbage_bytes() const { return parser_.garbage_bytes(); }
  static double step() { return dynamixel::kVelocityUnit; }  // rad/s: the quantizer's ε_t
  static constexpr double kMaxRate = 2.0;                    // rad/s: the tilt mechanism's rate limit

 private:
  // Sends a packet and waits for this servo's status; false on timeout. Throws on a dead port.
  bool transact(const dynamixel::Packet& p, dynamixel::Status& out);
  void expect_ok(const dynamixel::Packet& p, const std::string& what);

  DynamixelConfig config_;
  std::unique_ptr<SerialPort> port_;
  dynamixel::PacketParser parser_;
  dynamixel::Status last_{};
  bool got_ = false;
};

}  // namespace facetrack::base_tilt_driver

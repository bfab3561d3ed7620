// The driver's DDS-free core: the command watchdog in front of the hardware.
//
// Inputs:  wheel commands (m/s, rad/s) with their time, and the current time, in ns on the run's
//          clock.
// Outputs: the state read from the hardware and the driver status.
//
// The watchdog exists because a base such as the Create 2 keeps its last command forever: when no
// command has arrived for command_timeout, the driver writes zero speeds itself and says so.
//
// The driver is the last line of defence and trusts no sender: a command beyond the limits (the
// lower of the device's and the quantizer's) or not finite is refused and the robot stopped; a
// tilt command into a stop is refused for the tilt; speeding up is limited to max_wheel_accel and
// max_tilt_accel (slowing down never is), and toward a stop the tilt is braked so that it can
// stop at the range.
#pragma once

#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <string>

#include "facetrack/base_tilt_driver/hardware.h"
#include "facetrack/runtime/config_schema.h"

namespace facetrack::base_tilt_driver {

struct DriverConfig {
  std::string base = "sim";       // a BaseRegistry name: sim | create2
  std::string tilt = "sim";       // a TiltRegistry name: sim | dynamixel
  double rate = 50.0;             // Hz, RobotState rate in real time
  double command_timeout = 0.3;   // s
  double reconnect_period = 0.5;  // s between attempts to reopen a device that has gone
  // Above what the controller's own accel limit and the robust law's steps ask for, so that they
  // shape only a stranger's (or a bug's) jumps.
  double max_wheel_accel = 4.0;  // m/s² per wheel, speeding up
  double max_tilt_accel = 10.0;  // rad/s², speeding up; also the braking toward a stop
  // Every registered backend's own keys, by name (base_tilt_driver.<name>.*), at their defaults
  // until read. Shared, never changed after loading.
  std::map<std::string, std::shared_ptr<BaseRegistry::Options>> bases;
  std::map<std::string, std::shared_ptr<TiltRegistry::Options>> tilts;
  // Not keys: derived once from the deployment's shared facts (wheel base, tilt range) and the
  // limits of the device and the controller side, the lower of the two.
  BackendContext context;
  double max_wheel_speed = SimBase::kMaxSpeed;  // m/s per wheel
  double max_tilt_rate = SimTilt::kMaxRate;     // rad/s
  // s between two reads of the tilt angle (the longer of the driver's period and the camera's,
  // the lockstep step): toward a stop the tilt never moves further in one than the angle left.
  double read_period = 1.0 / 30.0;
  // rad/s: the quantizer's tilt step. The robust law (18) dithers by a step, so a command into a
  // stop no larger than this is our own pipeline at the stop: held at zero, not refused.
  double tilt_step = 0.0;

  DriverConfig();
  // What the chosen devices allow, before they are opened.
  DeviceLimits base_limits() const { return bases.at(base)->limits(); }
  DeviceLimits tilt_limits() const { return tilts.at(tilt)->limits(); }
  std::unique_ptr<BaseBackend> open_base() const { return bases.at(base)->open(context); }
  std::unique_ptr<TiltBackend> open_tilt() const { return tilts.at(tilt)->open(context); }
};

// Its keys: components.base_tilt_driver.*, with a section of its own keys per backend.
inline void declare(config::Fields& f, DriverConfig& c) {
  f.one_of("base", c.base, BaseRegistry::instance().names(), "the base backend");
  f.one_of("tilt", c.tilt, TiltRegistry::instance().names(), "the tilt backend");
  f.field("rate", c.rate, "Hz", config::in_range(1.0, 1000.0), "RobotState rate in real time");
  f.field("command_timeout", c.command_timeout, "s", config::positive(),
          "without a WheelCommand for this long the driver stops the robot");
  f.field("reconnect_period", c.reconnect_period, "s", config::positive(),
          "between attempts to reopen a device that has gone");
  f.field("max_wheel_accel", c.max_wheel_accel, "m/s²", config::positive(),
          "per wheel: no wheel speeds up faster, whatever it is sent (slowing down is never limited)");
  f.field("max_tilt_accel", c.max_tilt_accel, "rad/s²", config::positive(),
          "the tilt speeds up no faster, and brakes at this rate into a stop");
  // One section per backend name; a base and a tilt of the same name (sim) share it.
  std::set<std::string> names;
  for (const auto& [name, options] : c.bases) names.insert(name);
  for (const auto& [name, options] : c.tilts) names.insert(name);
  for (const std::string& name : names) {
    std::string doc;
    for (const auto& e : BaseRegistry::instance().entries())
      if (e.name == name) doc = e.doc;
    for (const auto& e : TiltRegistry::instance().entries())
      if (e.name == name) doc += (doc.empty() ? "" : "; ") + e.doc;
    f.section(name.c_str(), doc.c_str(), false, [&c, &name](config::Fields& g) {
      if (auto b = c.bases.find(name); b != c.bases.end()) b->second->declare(g);
      if (auto t = c.tilts.find(name); t != c.tilts.end()) t->second->declare(g);
    });
  }
  // Between two RobotState ticks the driver may not write at all (no command): a device with a
  // watchdog of its own would stop, and the driver fault, at every tick. Two ticks per watchdog.
  if (f.reading()) {
    for (const auto& [kind, limits] : {std::pair<std::string, DeviceLimits>{c.base, c.base_limits()},
                                       std::pair<std::string, DeviceLimits>{c.tilt, c.tilt_limits()}}) {
      if (limits.heard_within > 0.0 && 1.0 / c.rate > limits.heard_within / 2.0)
        f.fail("rate", "must be at least " + std::to_string(static_cast<int>(std::ceil(2.0 / limits.heard_within))) +
                           " Hz with the " + kind + " device: it stops by itself unless written every " +
                           std::to_string(static_cast<int>(std::lround(limits.heard_within * 1e3))) + " ms");
    }
  }
}

// What the driver did with a command.
enum class CommandOutcome {
  Applied,     // within every limit
  Limited,     // speeding up faster than the accel limits, or braked toward a tilt stop: shaped
  TiltAtStop,  // the tilt driving further into a stop: the tilt part refused (zero), the rest applied
  Beyond,      // beyond the device's or the quantizer's limits: refused, the robot stopped
  Rejected,    // a non-finite speed: no command at all; the robot stopped
};
// Whether the outcome refuses the sample, in whole or in part (counted as dropped).
inline bool refused(CommandOutcome o) {
  return o == CommandOutcome::TiltAtStop || o == CommandOutcome::Beyond || o == CommandOutcome::Rejected;
}

// Values match facetrack::msg::DriverStatus.
enum class DriverStatus { Ok = 0, WatchdogStop = 1, Fault = 2, Idle = 3 };

class DriverCore {
 public:
  // Configures and activates both devices; throws what configure() throws (SerialError).
  DriverCore(const DriverConfig& config, BaseBackend& base, TiltBackend& tilt);

  // A fresh command at `now_ns`, written to the hardware at once after the checks above (the
  // tilt's range against the last angle read).
  CommandOutcome command(std::int64_t now_ns, const WheelSpeeds& speeds);
  // Reads the hardware at `now_ns`, applies the watchdog, and stops a tilt that has reached its
  // range while still driving toward the stop. Returns the status.
  DriverStatus update(std::int64_t now_ns, HardwareState& state);
  // Zero speeds and no command in force: the next command is awaited (a second writer).
  void stop(std::int64_t now_ns);
  // Zero speeds, then deactivate.
  void shutdown(std::int64_t now_ns);
  // Opens both devices again after a fault (throws SerialError while one is absent); then idle,
  // with no command in force.
  void reconnect();
  DriverStatus status() const { return status_; }
  // "sim base + sim tilt", "Create 2 on /dev/ttyUSB0 + Dynamixel on /dev/ttyUSB1".
  std::string describe() const;
  // A base safety event (bump, wheel drop, mode fell to Passive), or "" when there is none.
  const std::string& safety_event() const { return safety_; }
  std::uint64_t device_errors() const { return base_.device_errors() + tilt_.device_errors(); }

 private:
  void write(std::int64_t now_ns, const WheelSpeeds& speeds);
  bool read(std::int64_t now_ns, HardwareState& state);
  // w_t braked toward a stop, at tilt angle phi.
  double brake(double w_t, double phi) const;

  std::int64_t timeout_ns_;
  double max_wheel_, max_tilt_;
  double wheel_accel_, tilt_accel_, read_period_, tilt_step_;
  double tilt_min_, tilt_max_;
  BaseBackend& base_;
  TiltBackend& tilt_;
  double phi_;
  WheelSpeeds current_;  // what the hardware was last told
  std::int64_t last_read_ns_ = 0;
  std::string safety_;
  std::int64_t last_command_ns_ = 0;
  bool have_command_ = false;
  DriverStatus status_ = DriverStatus::Idle;
};

}  // namespace facetrack::base_tilt_driver

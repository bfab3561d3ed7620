// The robot's hardware behind two interfaces, a base and a tilt, each with a lifecycle after
// ros2_control's hardware components: configure, activate, deactivate, then read and write.
//
// Inputs (write): base wheel speeds v_l, v_r in m/s; tilt rate w_t in rad/s.
// Outputs (read): odometry (z, x in m, θ in rad) and measured wheel speeds; tilt φ in rad and w_t.
// Every backend reports its own device limits (speed limit and step) before it is opened, so the
// quantizer's grid (ε, Table I) and the driver's clamp come from the device itself.
//
// Backends register by name (BaseRegistry, TiltRegistry) from their own source file, with their
// config keys: adding one touches no other file of the driver. Here: the sim base and sim tilt,
// which integrate the kinematics (1) exactly between calls.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "facetrack/model/geometry.h"
#include "facetrack/runtime/config_schema.h"

namespace facetrack::base_tilt_driver {

struct WheelSpeeds {
  double v_left = 0.0;   // m/s
  double v_right = 0.0;  // m/s
  double w_t = 0.0;      // rad/s
};

struct HardwareState {
  model::RobotPose pose;  // odometry and tilt
  WheelSpeeds measured;
};

// What a device allows.
struct DeviceLimits {
  double max = 0.0;   // m/s per wheel, or rad/s of tilt
  double step = 0.0;  // the device's command step (m/s or rad/s); 0: any value
  // s: the device stops by itself unless it hears from the driver this often (its own
  // watchdog, e.g. a Dynamixel's Bus Watchdog); 0: it waits for ever.
  double heard_within = 0.0;
};

struct BaseReading {
  model::RobotPose pose;               // odometry (φ unused)
  double v_left = 0.0, v_right = 0.0;  // m/s, measured
  bool safety_stop = false;            // the base stopped itself (bump, wheel drop, mode)
  std::string event;                   // why, when safety_stop
  int oi_mode = 0;
};

class BaseBackend {
 public:
  virtual ~BaseBackend() = default;
  // Opens the device. Throws SerialError (one line: port and device) while it is absent.
  virtual void configure() = 0;
  virtual void activate() {}
  // Leaves the base stopped; never throws.
  virtual void deactivate() = 0;
  // False when the device has gone (unplugged, silent).
  virtual bool read(std::int64_t now_ns, BaseReading& out) = 0;
  virtual bool write(std::int64_t now_ns, double v_left, double v_right) = 0;
  virtual std::string describe() const = 0;
  // Bytes the device sent that failed their checksum or framing.
  virtual std::uint64_t device_errors() const { return 0; }
};

class TiltBackend {
 public:
  virtual ~TiltBackend() = default;
  virtual void configure() = 0;  // throws SerialError
  virtual void activate() {}
  virtual void deactivate() = 0;  // leaves the tilt stopped; never throws
  virtual bool read(std::int64_t now_ns, double& phi, double& w_t) = 0;
  // `phi` is the last angle read: a backend holds zero past the tilt range toward the stop.
  virtual bool write(std::int64_t now_ns, double w_t, double phi) = 0;
  virtual std::string describe() const = 0;
  virtual std::uint64_t device_errors() const { return 0; }
};

// What every backend is built with: the robot's shared facts (derived once, from the deployment).
struct BackendContext {
  double wheel_base = 0.40;  // m, D
  double tilt_min = -0.6;    // rad, the mechanism's range
  double tilt_max = 1.2;     // rad
};

// A backend's config keys, its limits, and how to open it.
template <class Backend>
class BackendOptions {
 public:
  virtual ~BackendOptions() = default;
  virtual void declare(config::Fields& f) = 0;
  virtual DeviceLimits limits() const = 0;
  virtual std::unique_ptr<Backend> open(const BackendContext& ctx) const = 0;
};

// The options of a device whose config struct `Config` has a declare() and two free functions
// beside it: `DeviceLimits limits_of(const Config&)` and `Config in_context(Config,
// const BackendContext&)` (the shared facts it takes). Opening builds a `Device` from the config.
namespace detail {
// Found by argument-dependent lookup beside the config struct (a member `declare` would hide it).
template <class Config>
void declare_config(config::Fields& f, Config& c) {
  declare(f, c);
}
}  // namespace detail

template <class Backend, class Device, class Config>
class DeviceOptions : public BackendOptions<Backend> {
 public:
  void declare(config::Fields& f) override { detail::declare_config(f, config_); }
  DeviceLimits limits() const override { return limits_of(config_); }
  std::unique_ptr<Backend> open(const BackendContext& ctx) const override {
    return std::make_unique<Device>(in_context(config_, ctx));
  }

 private:
  Config config_;
};

// Backends by name. Each backend's source file adds itself with a static Registrar.
template <class Backend>
class Registry {
 public:
  using Options = BackendOptions<Backend>;
  using Factory = std::function<std::shared_ptr<Options>()>;
  struct Entry {
    std::string name;
    std::string doc;  // one line: what it is
    Factory options;  // a fresh set of options, at their defaults
  };
  static Registry& instance() {
    static Registry r;
    return r;
  }
  void add(Entry e) { entries_.push_back(std::move(e)); }
  const std::vector<Entry>& entries() const { return entries_; }
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& e : entries_) out.push_back(e.name);
    std::sort(out.begin(), out.end());  // registration order is link order: never rely on it
    return out;
  }

  struct Registrar {
    Registrar(std::string name, std::string doc, Factory f) {
      Registry::instance().add({std::move(name), std::move(doc), std::move(f)});
    }
  };

 private:
  std::vector<Entry> entries_;
};
using BaseRegistry = Registry<BaseBackend>;
using TiltRegistry = Registry<TiltBackend>;

// The sim base: the kinematics (1) integrated exactly between calls; the command written at t
// holds until the next write, as on a real base.
class SimBase : public BaseBackend {
 public:
  static constexpr double kMaxSpeed = 0.5;  // m/s per wheel, as the Create 2
  SimBase(double wheel_base, const model::RobotPose& initial);
  void configure() override {}
  void deactivate() override;
  bool read(std::int64_t now_ns, BaseReading& out) override;
  bool write(std::int64_t now_ns, double v_left, double v_right) override;
  std::string describe() const override { return "sim base"; }

 private:
  void advance_to(std::int64_t now_ns);
  double wheel_base_;
  model::RobotPose pose_;
  double v_left_ = 0.0, v_right_ = 0.0;
  std::int64_t t_ns_ = -1;
};

// The sim tilt: φ integrates w_t.
class SimTilt : public TiltBackend {
 public:
  static constexpr double kMaxRate = 2.0;  // rad/s
  explicit SimTilt(double initial_phi) : phi_(initial_phi) {}
  void configure() override {}
  void deactivate() override;
  bool read(std::int64_t now_ns, double& phi, double& w_t) override;
  bool write(std::int64_t now_ns, double w_t, double phi) override;
  std::string describe() const override { return "sim tilt"; }

 private:
  void advance_to(std::int64_t now_ns);
  double phi_;
  double w_t_ = 0.0;
  std::int64_t t_ns_ = -1;
};

}  // namespace facetrack::base_tilt_driver

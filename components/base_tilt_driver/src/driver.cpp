#include "facetrack/base_tilt_driver/driver.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

namespace facetrack::base_tilt_driver {

using config::in_range;
using config::positive;

DriverConfig::DriverConfig() {
  for (const auto& e : BaseRegistry::instance().entries()) bases[e.name] = e.options();
  for (const auto& e : TiltRegistry::instance().entries()) tilts[e.name] = e.options();
}

void declare(config::Fields& f, DriverConfig& c) {
  f.one_of("base", c.base, BaseRegistry::instance().names(), "the base backend");
  f.one_of("tilt", c.tilt, TiltRegistry::instance().names(), "the tilt backend");
  f.field("rate", c.rate, "Hz", in_range(1.0, 1000.0), "RobotState rate in real time");
  f.field("command_timeout", c.command_timeout, "s", positive(),
          "without a WheelCommand for this long the driver stops the robot");
  f.field("reconnect_period", c.reconnect_period, "s", positive(), "between attempts to reopen a device that has gone");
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
}

DriverCore::DriverCore(const DriverConfig& config, BaseBackend& base, TiltBackend& tilt)
    : timeout_ns_(static_cast<std::int64_t>(std::llround(config.command_timeout * 1e9))),
      max_wheel_(config.max_wheel_speed),
      max_tilt_(config.max_tilt_rate),
      base_(base),
      tilt_(tilt),
      phi_(0.0) {
  base_.configure();
  tilt_.configure();
  base_.activate();
  tilt_.activate();
}

std::string DriverCore::describe() const { return base_.describe() + " + " + tilt_.describe(); }

void DriverCore::write(std::int64_t now_ns, const WheelSpeeds& speeds) {
  bool ok = base_.write(now_ns, speeds.v_left, speeds.v_right);
  ok = tilt_.write(now_ns, speeds.w_t, phi_) && ok;
  if (!ok) status_ = DriverStatus::Fault;
}

bool DriverCore::read(std::int64_t now_ns, HardwareState& state) {
  BaseReading r;
  if (!base_.read(now_ns, r)) return false;
  state.pose.z = r.pose.z;
  state.pose.x = r.pose.x;
  state.pose.theta = r.pose.theta;
  state.measured.v_left = r.v_left;
  state.measured.v_right = r.v_right;
  safety_ = r.safety_stop ? r.event : "";
  double w_t = 0.0;
  if (!tilt_.read(now_ns, phi_, w_t)) return false;
  state.pose.phi = phi_;
  state.measured.w_t = w_t;
  return safety_.empty();
}

bool DriverCore::command(std::int64_t now_ns, const WheelSpeeds& speeds) {
  WheelSpeeds s = speeds;
  // A non-finite speed is no command at all: stop.
  if (!std::isfinite(s.v_left) || !std::isfinite(s.v_right) || !std::isfinite(s.w_t)) s = WheelSpeeds{};
  s.v_left = std::clamp(s.v_left, -max_wheel_, max_wheel_);
  s.v_right = std::clamp(s.v_right, -max_wheel_, max_wheel_);
  s.w_t = std::clamp(s.w_t, -max_tilt_, max_tilt_);
  last_command_ns_ = now_ns;
  have_command_ = true;
  write(now_ns, s);
  if (status_ != DriverStatus::Fault) status_ = DriverStatus::Ok;
  return s.v_left != speeds.v_left || s.v_right != speeds.v_right || s.w_t != speeds.w_t;
}

DriverStatus DriverCore::update(std::int64_t now_ns, HardwareState& state) {
  if (!read(now_ns, state)) {
    status_ = DriverStatus::Fault;
    write(now_ns, WheelSpeeds{});  // best effort: the device may be gone
    state.measured = WheelSpeeds{};
    have_command_ = false;
    return status_;
  }
  if (have_command_ && status_ == DriverStatus::Ok && now_ns - last_command_ns_ > timeout_ns_) {
    write(now_ns, WheelSpeeds{});
    if (status_ != DriverStatus::Fault) status_ = DriverStatus::WatchdogStop;
    state.measured = WheelSpeeds{};
  }
  return status_;
}

void DriverCore::reconnect() {
  base_.configure();
  tilt_.configure();
  safety_.clear();
  have_command_ = false;
  status_ = DriverStatus::Idle;
}

void DriverCore::shutdown(std::int64_t now_ns) {
  write(now_ns, WheelSpeeds{});
  base_.deactivate();
  tilt_.deactivate();
}

}  // namespace facetrack::base_tilt_driver

#include "facetrack/base_tilt_driver/dynamixel_tilt.h"

#include <chrono>
#include <cmath>

namespace facetrack::base_tilt_driver {

namespace dx = dynamixel;

DynamixelTilt::DynamixelTilt(const DynamixelConfig& config)
    : config_(config), parser_([this](const dx::Status& s, std::uint8_t inst) {
        if (inst == dx::kStatus && s.id == config_.id) {
          last_ = s;
          got_ = true;
        }
      }) {}

bool DynamixelTilt::transact(const dx::Packet& p, dx::Status& out) {
  got_ = false;
  port_->write(p.data(), p.size);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(config_.response_timeout_ms);
  std::uint8_t buf[128];
  while (!got_) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()).count();
    if (left <= 0) return false;
    const std::size_t n = port_->read(buf, sizeof buf, static_cast<int>(left));
    parser_.feed(buf, n);
  }
  out = last_;
  return true;
}

void DynamixelTilt::expect_ok(const dx::Packet& p, const std::string& what) {
  dx::Status s;
  const std::string who = config_.port + ": Dynamixel ID " + std::to_string(config_.id) + ": ";
  if (!transact(p, s)) throw SerialError(who + what + ": no answer");
  if (s.error & 0x7F) throw SerialError(who + what + ": " + dx::error_text(s.error));
}

void DynamixelTilt::configure() {
  port_.reset();  // the old descriptor first: the port is locked to one open at a time
  port_ = std::make_unique<SerialPort>(config_.port, config_.baud, "Dynamixel ID " + std::to_string(config_.id));
  parser_.discard();
  const auto id = static_cast<std::uint8_t>(config_.id);
  dx::Status s;
  if (!transact(dx::ping(id), s))
    throw SerialError(config_.port + ": Dynamixel ID " + std::to_string(config_.id) + ": no answer to Ping at " +
                      std::to_string(config_.baud) + " baud (wrong ID or baud rate?)");
  expect_ok(dx::write_u8(id, dx::kTorqueEnable, 0), "torque off");
  expect_ok(dx::write_u8(id, dx::kBusWatchdog, 0), "clear the bus watchdog");
  expect_ok(dx::write_u8(id, dx::kOperatingMode, dx::kVelocityMode), "velocity mode");
  expect_ok(dx::write_u8(id, dx::kTorqueEnable, 1), "torque on");
  const int units = std::max(1, std::min(127, config_.watchdog_ms / 20));
  expect_ok(dx::write_u8(id, dx::kBusWatchdog, static_cast<std::uint8_t>(units)), "arm the bus watchdog");
}

bool DynamixelTilt::read(std::int64_t, double& phi, double& w_t) {
  dx::Status s;
  try {
    if (!transact(dx::read(static_cast<std::uint8_t>(config_.id), dx::kPresentVelocity, 8), s) || s.size < 8)
      return false;
  } catch (const SerialError&) {
    return false;
  }
  w_t = s.i32(0) * dx::kVelocityUnit;
  phi = s.i32(4) * dx::kRadPerPulse - config_.zero_offset;
  return true;
}

bool DynamixelTilt::write(std::int64_t, double w_t, double phi) {
  if ((phi >= config_.tilt_max && w_t > 0.0) || (phi <= config_.tilt_min && w_t < 0.0)) w_t = 0.0;
  const auto units = static_cast<std::int32_t>(std::lround(w_t / dx::kVelocityUnit));
  dx::Status s;
  try {
    return transact(dx::write_i32(static_cast<std::uint8_t>(config_.id), dx::kGoalVelocity, units), s) &&
           !(s.error & 0x7F);
  } catch (const SerialError&) {
    return false;
  }
}

void DynamixelTilt::deactivate() {
  if (!port_) return;
  try {
    dx::Status s;
    transact(dx::write_i32(static_cast<std::uint8_t>(config_.id), dx::kGoalVelocity, 0), s);
  } catch (const SerialError&) {
  }
}

DeviceLimits limits_of(const DynamixelConfig& c) {
  return {DynamixelTilt::kMaxRate, DynamixelTilt::step(), c.watchdog_ms * 1e-3};
}

DynamixelConfig in_context(DynamixelConfig c, const BackendContext& ctx) {
  c.tilt_min = ctx.tilt_min;
  c.tilt_max = ctx.tilt_max;
  return c;
}

namespace {

const TiltRegistry::Registrar registrar("dynamixel", "X-series servo, Protocol 2.0, velocity mode", [] {
  return std::make_shared<DeviceOptions<TiltBackend, DynamixelTilt, DynamixelConfig>>();
});

}  // namespace

}  // namespace facetrack::base_tilt_driver

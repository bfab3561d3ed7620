#include "facetrack/base_tilt_driver/create2_base.h"

#include <chrono>
#include <cmath>

namespace facetrack::base_tilt_driver {

Create2Base::Create2Base(const Create2Config& config)
    : config_(config), parser_([this](const create2::SensorFrame& f) { on_frame(f); }), odometry_(config.wheel_base) {}

void Create2Base::send(const std::uint8_t* data, std::size_t n) { port_->write(data, n); }

void Create2Base::configure() {
  port_.reset();  // the old descriptor first: the port is locked to one open at a time
  port_ = std::make_unique<SerialPort>(config_.port, config_.baud, "Create 2 base");
  odometry_.reset();
  parser_.discard();
  have_frame_ = false;
  have_counts_ = false;
  state_ = BaseReading{};
  const std::uint8_t start[] = {create2::kStart, config_.full_mode ? create2::kFull : create2::kSafe};
  send(start, sizeof start);
  // The robot keeps its last Drive Direct forever, even across a lost link: stop it first.
  const auto zero = create2::drive_direct(0, 0);
  send(zero.data(), zero.size());
  const auto stream = create2::stream_request();
  send(stream.data(), stream.size());
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(config_.first_frame_timeout_ms);
  BaseReading r;
  while (!have_frame_ && std::chrono::steady_clock::now() < deadline) read(0, r);
  if (!have_frame_)
    throw SerialError(config_.port + ": Create 2 base: no sensor stream within " +
                      std::to_string(config_.first_frame_timeout_ms) + " ms (powered on, and at " +
                      std::to_string(config_.baud) + " baud?)");
}

void Create2Base::on_frame(const create2::SensorFrame& f) {
  have_frame_ = true;
  if (f.has_counts) {
    odometry_.update(f.left_count, f.right_count);
    // Measured speeds: encoder counts between frames over the time between them (about 15 ms).
    const auto now = std::chrono::steady_clock::now();
    if (have_counts_) {
      const double dt = std::chrono::duration<double>(now - last_counts_at_).count();
      if (dt > 1e-3) {
        const auto dl = static_cast<std::int16_t>(static_cast<std::uint16_t>(f.left_count - last_left_));
        const auto dr = static_cast<std::int16_t>(static_cast<std::uint16_t>(f.right_count - last_right_));
        state_.v_left = dl * create2::kMmPerCount * 1e-3 / dt;
        state_.v_right = dr * create2::kMmPerCount * 1e-3 / dt;
      }
    }
    have_counts_ = true;
    last_left_ = f.left_count;
    last_right_ = f.right_count;
    last_counts_at_ = now;
  }
  if (f.has_mode) state_.oi_mode = f.oi_mode;
  std::string event;
  if (f.has_bumps && (f.bumps_wheeldrops & 0x0C))
    event = "wheel drop";
  else if (f.has_bumps && (f.bumps_wheeldrops & 0x03))
    event = "bump";
  else if (f.has_mode && f.oi_mode < 2)
    event = "OI mode fell to " + std::string(f.oi_mode == 1 ? "Passive" : "Off");
  if (!event.empty() && !state_.safety_stop) {
    state_.safety_stop = true;
    state_.event = event;
    write(0, 0.0, 0.0);
  }
}

bool Create2Base::read(std::int64_t, BaseReading& out) {
  std::uint8_t buf[256];
  try {
    for (int i = 0; i < 8; ++i) {  // drain what is there, without waiting
      const std::size_t n = port_->read(buf, sizeof buf, i == 0 ? 2 : 0);
      if (n == 0) break;
      parser_.feed(buf, n);
    }
  } catch (const SerialError&) {
    return false;
  }
  state_.pose.z = odometry_.pose().z;
  state_.pose.x = odometry_.pose().x;
  state_.pose.theta = odometry_.pose().theta;
  out = state_;
  return true;
}

bool Create2Base::write(std::int64_t, double v_left, double v_right) {
  if (state_.safety_stop) v_left = v_right = 0.0;
  const auto b = create2::drive_direct(static_cast<int>(std::lround(v_right * 1000.0)),
                                       static_cast<int>(std::lround(v_left * 1000.0)));
  try {
    send(b.data(), b.size());
  } catch (const SerialError&) {
    return false;  // gone: the driver reconnects
  }
  return true;
}

void Create2Base::deactivate() {
  if (!port_) return;
  try {
    const auto zero = create2::drive_direct(0, 0);
    send(zero.data(), zero.size());
    const std::uint8_t stop = create2::kStop;
    send(&stop, 1);
  } catch (const SerialError&) {
    // The device is gone: nothing left to stop.
  }
}

DeviceLimits limits_of(const Create2Config& c) {
  return {kCreate2MaxSpeed, c.effective_steps ? kCreate2EffectiveStep : kCreate2CommandStep};
}

Create2Config in_context(Create2Config c, const BackendContext& ctx) {
  c.wheel_base = ctx.wheel_base;
  return c;
}

namespace {

const BaseRegistry::Registrar registrar("create2", "iRobot Create 2 Open Interface", [] {
  return std::make_shared<DeviceOptions<BaseBackend, Create2Base, Create2Config>>();
});

}  // namespace

}  // namespace facetrack::base_tilt_driver

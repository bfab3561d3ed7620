#include "facetrack/base_tilt_driver/driver.h"

#include <cmath>
#include <stdexcept>

namespace facetrack::base_tilt_driver {

DriverCore::DriverCore(const DriverConfig& config, BaseTiltHardware& hardware)
    : timeout_ns_(static_cast<std::int64_t>(std::llround(config.command_timeout * 1e9))),
      hardware_(hardware) {
  if (hardware_.configure() != HwStatus::Ok || hardware_.activate() != HwStatus::Ok)
    throw std::runtime_error(hardware_.describe() + ": cannot configure and activate");
}

void DriverCore::write(std::int64_t now_ns, const WheelSpeeds& speeds) {
  if (hardware_.write(now_ns, speeds) != HwStatus::Ok) status_ = DriverStatus::Fault;
}

void DriverCore::command(std::int64_t now_ns, const WheelSpeeds& speeds) {
  last_command_ns_ = now_ns;
  have_command_ = true;
  write(now_ns, speeds);
  if (status_ != DriverStatus::Fault) status_ = DriverStatus::Ok;
}

DriverStatus DriverCore::update(std::int64_t now_ns, HardwareState& state) {
  if (hardware_.read(now_ns, state) != HwStatus::Ok) {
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

void DriverCore::reset() {
  have_command_ = false;
  status_ = DriverStatus::Idle;
}

void DriverCore::shutdown(std::int64_t now_ns) {
  write(now_ns, WheelSpeeds{});
  hardware_.deactivate();
}

}  // namespace facetrack::base_tilt_driver

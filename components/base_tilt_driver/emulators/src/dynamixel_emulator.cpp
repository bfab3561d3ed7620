#include "facetrack/emulators/dynamixel_emulator.h"

#include <cmath>
#include <cstring>
#include <random>
#include <stdexcept>

namespace facetrack::emulators {

namespace dx = base_tilt_driver::dynamixel;

DynamixelEmulator::DynamixelEmulator(std::uint8_t id, const std::string& link)
    : id_(id), pty_(link, 57600), parser_([this](const dx::Status& p, std::uint8_t inst) { on_packet(p, inst); }) {
  table_[0] = 0x24, table_[1] = 0x04;  // model number 1060 (XL430-W250)
  table_[6] = 46;                      // firmware
  table_[7] = id;
  table_[8] = 1;                   // 57600 baud
  table_[dx::kOperatingMode] = 3;  // position mode, the factory default
  put32(dx::kPresentPosition, static_cast<std::int32_t>(position_));
  thread_ = std::thread([this] { run(); });
}

DynamixelEmulator::~DynamixelEmulator() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

std::string DynamixelEmulator::port() const { return pty_.port(); }
std::uint8_t DynamixelEmulator::reg8(std::uint16_t a) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return table_[a];
}
std::int32_t DynamixelEmulator::reg32(std::uint16_t a) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return reg32_unlocked(a);
}
std::int32_t DynamixelEmulator::reg32_unlocked(std::uint16_t a) const {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | table_[static_cast<std::size_t>(a + i)];
  return static_cast<std::int32_t>(v);
}
bool DynamixelEmulator::watchdog_tripped() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return tripped_;
}
std::vector<DynamixelEmulator::GoalWrite> DynamixelEmulator::goal_writes() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return goals_;
}
bool DynamixelEmulator::wait_for_goal(std::int32_t value, std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(mutex_);
  return changed_.wait_for(lock, timeout, [&] { return !goals_.empty() && goals_.back().value == value; });
}
bool DynamixelEmulator::wait_for_trip(std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(mutex_);
  return changed_.wait_for(lock, timeout, [&] { return tripped_; });
}
void DynamixelEmulator::set_mute(bool mute) {
  std::lock_guard<std::mutex> lock(mutex_);
  mute_ = mute;
}
void DynamixelEmulator::inject_garbage(std::size_t n) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::mt19937 rng(static_cast<unsigned>(n));
  for (std::size_t i = 0; i < n; ++i) garbage_.push_back(static_cast<std::uint8_t>(rng()));
}
void DynamixelEmulator::corrupt_next_status() {
  std::lock_guard<std::mutex> lock(mutex_);
  corrupt_ = true;
}
void DynamixelEmulator::unplug() { pty_.unplug(); }
void DynamixelEmulator::replug() { pty_.replug(); }

void DynamixelEmulator::put32(std::uint16_t a, std::int32_t value) {
  const auto u = static_cast<std::uint32_t>(value);
  for (int i = 0; i < 4; ++i) table_[static_cast<std::size_t>(a + i)] = static_cast<std::uint8_t>(u >> (8 * i));
}

void DynamixelEmulator::reply(std::uint8_t error, const std::uint8_t* params, std::size_t n) {
  if (mute_) return;
  dx::Packet p = dx::status(id_, error, params, n);
  if (corrupt_) {
    p.bytes[p.size - 1] ^= 0x5A;
    corrupt_ = false;
  }
  std::vector<std::uint8_t> out(garbage_);
  garbage_.clear();
  out.insert(out.end(), p.data(), p.data() + p.size);
  pty_.write(out.data(), out.size());
}

void DynamixelEmulator::on_packet(const dx::Status& p, std::uint8_t inst) {
  if (inst == dx::kStatus || (p.id != id_ && p.id != dx::kBroadcast)) return;
  last_packet_ = std::chrono::steady_clock::now();
  const bool torque = table_[dx::kTorqueEnable] != 0;
  switch (inst) {
    case dx::kPing: {
      const std::uint8_t r[3] = {table_[0], table_[1], table_[6]};
      reply(0, r, 3);
      break;
    }
    case dx::kRead: {
      if (p.size < 4) {
        reply(5, nullptr, 0);
        break;
      }
      const std::size_t a = p.params[0] | (p.params[1] << 8), n = p.params[2] | (p.params[3] << 8);
      if (a + n > table_.size() || n > 64) {
        reply(4, nullptr, 0);
        break;
      }
      reply(0, table_.data() + a, n);
      break;
    }
    case dx::kWrite: {
      if (p.size < 3) {
        reply(5, nullptr, 0);
        break;
      }
      const std::size_t a = p.params[0] | (p.params[1] << 8), n = p.size - 2;
      if (a + n > table_.size()) {
        reply(4, nullptr, 0);
        break;
      }
      // EEPROM (below 64) only with torque off; goals refused while the watchdog has tripped.
      const bool goal = a <= dx::kGoalVelocity && a + n > dx::kGoalVelocity;
      if ((a < dx::kTorqueEnable && torque) || (goal && tripped_)) {
        if (goal) {
          std::int32_t v = 0;
          std::memcpy(&v, &p.params[2 + (dx::kGoalVelocity - a)], 4);
          goals_.push_back({last_packet_, v, false});
        }
        reply(7, nullptr, 0);
        changed_.notify_all();
        break;
      }
      std::memcpy(&table_[a], &p.params[2], n);
      if (a <= dx::kBusWatchdog && a + n > dx::kBusWatchdog && table_[dx::kBusWatchdog] == 0) tripped_ = false;
      if (goal) goals_.push_back({last_packet_, reg32_unlocked(dx::kGoalVelocity), true});
      reply(0, nullptr, 0);
      changed_.notify_all();
      break;
    }
    default:
      reply(2, nullptr, 0);  // instruction error
  }
}

void DynamixelEmulator::run() {
  auto last = std::chrono::steady_clock::now();
  std::uint8_t buf[256];
  while (!stop_.load()) {
    const std::size_t n = pty_.read(buf, sizeof buf, 2);
    const auto now = std::chrono::steady_clock::now();
    std::lock_guard<std::mutex> lock(mutex_);
    if (n > 0) parser_.feed(buf, n);
    const std::uint8_t wd = table_[dx::kBusWatchdog];
    if (wd > 0 && wd != 0xFF && table_[dx::kTorqueEnable] && !tripped_ &&
        now - last_packet_ > std::chrono::milliseconds(20 * wd)) {
      tripped_ = true;
      put32(dx::kGoalVelocity, 0);
      table_[dx::kBusWatchdog] = 0xFF;  // -1: the watchdog has fired
      changed_.notify_all();
    }
    const double dt = std::chrono::duration<double>(now - last).count();
    last = now;
    const bool moving = table_[dx::kTorqueEnable] && table_[dx::kOperatingMode] == dx::kVelocityMode;
    const std::int32_t vel = moving ? reg32_unlocked(dx::kGoalVelocity) : 0;
    put32(dx::kPresentVelocity, vel);
    position_ += vel * 0.229 / 60.0 * 4096.0 * dt;
    put32(dx::kPresentPosition, static_cast<std::int32_t>(std::lround(position_)));
  }
}

namespace {
const EmulatorRegistry::Registrar registrar("dynamixel", [](const std::string& link) {
  return std::make_unique<DynamixelEmulator>(1, link);
});
}  // namespace

}  // namespace facetrack::emulators

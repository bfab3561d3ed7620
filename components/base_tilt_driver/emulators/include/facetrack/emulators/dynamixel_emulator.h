// A Dynamixel X-series servo (XM430/XL430 control table) on a pseudo-terminal, speaking Protocol
// 2.0: Ping, Read and Write against a control table, velocity mode kinematics, and the Bus
// Watchdog (98): with no packet for watchdog x 20 ms the servo stops, and Goal Velocity writes are
// refused (access error) until 0 is written to the watchdog.
//
// Inputs:  instruction packets written to port().
// Outputs: status packets; a record of every Goal Velocity written, with its arrival time.
// Faults on command: mute (no answers), garbage, a bad CRC, unplugging.
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "facetrack/base_tilt_driver/dynamixel.h"
#include "facetrack/emulators/emulator.h"
#include "facetrack/emulators/pty.h"

namespace facetrack::emulators {

class DynamixelEmulator : public Emulator {
 public:
  struct GoalWrite {
    std::chrono::steady_clock::time_point at;
    std::int32_t value;  // 0.229 rpm units
    bool accepted;
  };

  explicit DynamixelEmulator(std::uint8_t id = 1, const std::string& link = "");
  ~DynamixelEmulator();
  DynamixelEmulator(const DynamixelEmulator&) = delete;
  DynamixelEmulator& operator=(const DynamixelEmulator&) = delete;

  std::string port() const override;
  std::uint8_t reg8(std::uint16_t address) const;
  std::int32_t reg32(std::uint16_t address) const;
  bool watchdog_tripped() const;
  std::vector<GoalWrite> goal_writes() const;
  // Waits until the newest Goal Velocity written is `value`, or the timeout.
  bool wait_for_goal(std::int32_t value, std::chrono::milliseconds timeout) const;
  // Waits until the bus watchdog has fired, or the timeout.
  bool wait_for_trip(std::chrono::milliseconds timeout) const;

  void set_mute(bool mute);
  void inject_garbage(std::size_t n);
  void corrupt_next_status();
  void unplug();
  void replug();

 private:
  void run();
  void on_packet(const base_tilt_driver::dynamixel::Status& p, std::uint8_t inst);
  void reply(std::uint8_t error, const std::uint8_t* params, std::size_t n);
  void put32(std::uint16_t address, std::int32_t value);
  std::int32_t reg32_unlocked(std::uint16_t address) const;

  std::uint8_t id_;
  Pty pty_;
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  std::atomic<bool> stop_{false};
  std::array<std::uint8_t, 256> table_{};
  double position_ = 2048.0;  // pulses
  bool tripped_ = false;
  bool mute_ = false, corrupt_ = false;
  std::vector<std::uint8_t> garbage_;
  std::vector<GoalWrite> goals_;
  std::chrono::steady_clock::time_point last_packet_{};
  base_tilt_driver::dynamixel::PacketParser parser_;
  std::thread thread_;
};

}  // namespace facetrack::emulators

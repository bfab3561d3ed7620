// A Create 2 base on a pseudo-terminal: it plays the robot's side of the Open Interface so the
// create2 backend (and a user without a robot) can be tested for real, bytes and all.
//
// Inputs:  OI commands written to port(): Start, Safe, Full, Stop, Drive Direct, Stream.
// Outputs: sensor stream frames every 15 ms (encoders 43/44 from the simulated wheels, OI mode 35,
//          bumps and wheel drops 7), and a record of every Drive Direct with its arrival time.
// Faults on command: garbage bytes, a bad checksum, a dropped frame, a bump or wheel drop, and
// unplugging (the pty closes; port() then dangles until replug()).
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "facetrack/emulators/emulator.h"
#include "facetrack/emulators/pty.h"

namespace facetrack::emulators {

class Create2Emulator : public Emulator {
 public:
  struct Drive {
    std::chrono::steady_clock::time_point at;
    std::int64_t system_ns;  // the same moment on the system clock, which DDS stamps use
    int right_mm_s, left_mm_s;
  };

  // `link` (optional): a symlink to the pty that survives unplug/replug, as a udev name would.
  explicit Create2Emulator(const std::string& link = "");
  ~Create2Emulator();
  Create2Emulator(const Create2Emulator&) = delete;
  Create2Emulator& operator=(const Create2Emulator&) = delete;

  std::string port() const override;
  int oi_mode() const;                // 0 Off, 1 Passive, 2 Safe, 3 Full
  std::vector<Drive> drives() const;  // every Drive Direct received
  // "received_ns,right_mm_s,left_mm_s", a row per Drive Direct (for bench/latency's serial hop).
  std::string log_csv() const override;
  bool streaming() const;
  // Waits until the newest Drive Direct received is (right, left), or the timeout.
  bool wait_for_drive(int right_mm_s, int left_mm_s, std::chrono::milliseconds timeout) const;
  // Waits until the OI mode is `mode`, or the timeout.
  bool wait_for_mode(int mode, std::chrono::milliseconds timeout) const;

  void inject_garbage(std::size_t n);
  void corrupt_next_frame();
  void drop_next_frame();
  void set_bump(bool pressed);
  void set_wheel_drop(bool dropped);  // in Safe mode the robot falls back to Passive and stops
  void unplug();
  void replug();

 private:
  void run();
  void on_byte(std::uint8_t b);
  void send_frame(double dt);

  Pty pty_;
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;  // every command processed
  bool plugged_ = true;
  std::atomic<bool> stop_{false};
  // Robot state (guarded by mutex_).
  int mode_ = 0;
  int right_ = 0, left_ = 0;
  double left_counts_ = 0, right_counts_ = 0;
  std::vector<std::uint8_t> stream_ids_;
  bool streaming_ = false;
  std::uint8_t bumps_ = 0;
  std::vector<Drive> drives_;
  std::vector<std::uint8_t> pending_garbage_;
  bool corrupt_ = false, drop_ = false;
  // Command decoding.
  std::vector<std::uint8_t> cmd_;
  std::thread thread_;
};

}  // namespace facetrack::emulators

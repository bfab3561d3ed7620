// The iRobot Create 2 Open Interface, the bytes only: commands, the sensor stream parser, and
// odometry from the wheel encoders. No I/O here.
//
// Inputs:  wheel speeds in mm/s (int16, -500..500), stream bytes from the robot.
// Outputs: command bytes; parsed sensor frames (encoders 43/44, OI mode 35, bumps and wheel
//          drops 7); the pose (m, rad) integrated from encoder counts.
//
// Facts (OI spec, 2016): Drive Direct is [145][R_hi][R_lo][L_hi][L_lo], right wheel first,
// big-endian. A stream frame is [19][n][id][data]...[checksum] every 15 ms, and the 8-bit sum of the
// whole frame is 0. Encoder counts are 16-bit and wrap; one count is π·72/508.8 mm.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>

#include "facetrack/model/geometry.h"

namespace facetrack::base_tilt_driver::create2 {

constexpr std::uint8_t kStart = 128, kSafe = 131, kFull = 132, kStop = 173, kDriveDirect = 145, kStream = 148,
                       kPauseResume = 150;
constexpr std::uint8_t kFrameHeader = 19;
constexpr std::uint8_t kPacketBumps = 7, kPacketOiMode = 35, kPacketLeftCount = 43, kPacketRightCount = 44;
constexpr double kMmPerCount = 3.14159265358979323846 * 72.0 / 508.8;
constexpr double kWheelBase = 0.235;  // m
constexpr int kMaxSpeed = 500;        // mm/s per wheel

// Drive Direct, speeds clamped to ±500 mm/s.
std::array<std::uint8_t, 5> drive_direct(int right_mm_s, int left_mm_s);
// Start a stream of encoders 43/44, OI mode 35 and bumps/wheel drops 7.
std::array<std::uint8_t, 6> stream_request();

// Data bytes of a sensor packet, or 0 for an id this parser does not know.
int packet_size(std::uint8_t id);

struct SensorFrame {
  bool has_counts = false;
  std::uint16_t left_count = 0, right_count = 0;
  bool has_mode = false;
  std::uint8_t oi_mode = 0;  // 0 Off, 1 Passive, 2 Safe, 3 Full
  bool has_bumps = false;
  std::uint8_t bumps_wheeldrops = 0;  // bits 0-1 bumps, bits 2-3 wheel drops
};

// Feeds stream bytes in any chunks; calls `on_frame` for every frame whose checksum holds, and
// resyncs on the next header after garbage, a bad checksum or a packet id it cannot size.
class StreamParser {
 public:
  explicit StreamParser(std::function<void(const SensorFrame&)> on_frame) : on_frame_(std::move(on_frame)) {}
  void feed(const std::uint8_t* data, std::size_t size);
  // Forgets a partly received frame: a reopened port starts afresh. The counters stay.
  void discard() { have_ = 0; }
  std::uint64_t frames() const { return frames_; }
  std::uint64_t checksum_errors() const { return checksum_errors_; }
  std::uint64_t garbage_bytes() const { return garbage_; }

 private:
  void drain();
  void drop(std::size_t n);
  bool parse(std::size_t total, SensorFrame& f) const;
  std::function<void(const SensorFrame&)> on_frame_;
  std::array<std::uint8_t, 255 + 3> buf_{};  // the longest frame: n = 255
  std::size_t have_ = 0;
  std::uint64_t frames_ = 0, checksum_errors_ = 0, garbage_ = 0;
};

// Pose from encoder counts: wrap-around handled as signed 16-bit deltas.
class Odometry {
 public:
  explicit Odometry(double wheel_base = kWheelBase) : wheel_base_(wheel_base) {}
  void update(std::uint16_t left, std::uint16_t right);
  const model::RobotPose& pose() const { return pose_; }
  void reset() { started_ = false; }

 private:
  double wheel_base_;
  bool started_ = false;
  std::uint16_t left_ = 0, right_ = 0;
  model::RobotPose pose_;
};

}  // namespace facetrack::base_tilt_driver::create2

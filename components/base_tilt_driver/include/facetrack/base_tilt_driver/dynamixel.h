// ROBOTIS Dynamixel Protocol 2.0, the bytes only: instruction packets, status packets, CRC-16 and
// byte stuffing, and the XM430/XL430 control-table addresses facetrack uses. No I/O here.
//
// Inputs:  an id, an instruction and its parameters; status bytes from the servo.
// Outputs: packet bytes; parsed status packets (id, error byte, parameters).
//
// Facts (e-Manual): FF FF FD 00 | ID | LEN_L LEN_H | INST | params | CRC_L CRC_H, LEN = stuffed
// params + 3, little-endian. Between INST and the CRC every FF FF FD becomes FF FF FD FD; LEN and
// the CRC are computed after stuffing. CRC-16: polynomial 0x8005, init 0, no reflection, over
// every byte from the first FF to the last parameter. Status packets use INST 0x55.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>

namespace facetrack::base_tilt_driver::dynamixel {

constexpr std::uint8_t kPing = 0x01, kRead = 0x02, kWrite = 0x03, kReboot = 0x08, kStatus = 0x55;
constexpr std::uint8_t kBroadcast = 0xFE;
// XM430/XL430 control table.
constexpr std::uint16_t kOperatingMode = 11, kTorqueEnable = 64, kBusWatchdog = 98, kGoalVelocity = 104,
                        kPresentVelocity = 128, kPresentPosition = 132;
constexpr std::uint8_t kVelocityMode = 1;
constexpr double kVelocityUnit = 0.229 * 2.0 * 3.14159265358979323846 / 60.0;  // rad/s per unit
constexpr double kRadPerPulse = 2.0 * 3.14159265358979323846 / 4096.0;

std::uint16_t crc16(const std::uint8_t* data, std::size_t size);

// A packet in a fixed buffer: no heap allocation on the control path.
struct Packet {
  std::array<std::uint8_t, 128> bytes{};
  std::size_t size = 0;
  const std::uint8_t* data() const { return bytes.data(); }
};

// An instruction packet, with stuffing, LEN and CRC.
Packet instruction(std::uint8_t id, std::uint8_t inst, const std::uint8_t* params, std::size_t n);
Packet ping(std::uint8_t id);
Packet read(std::uint8_t id, std::uint16_t address, std::uint16_t length);
Packet write(std::uint8_t id, std::uint16_t address, const std::uint8_t* data, std::size_t n);
Packet write_u8(std::uint8_t id, std::uint16_t address, std::uint8_t value);
Packet write_i32(std::uint8_t id, std::uint16_t address, std::int32_t value);
// A status packet (the servo's side; the emulator and tests build these).
Packet status(std::uint8_t id, std::uint8_t error, const std::uint8_t* params, std::size_t n);

struct Status {
  std::uint8_t id = 0;
  std::uint8_t error = 0;  // bit 7: hardware alert; low bits: 1 result, 2 instruction, 3 CRC,
                           // 4 data range, 5 data length, 6 data limit, 7 access
  std::array<std::uint8_t, 64> params{};
  std::size_t size = 0;
  std::int32_t i32(std::size_t at = 0) const;
};

const char* error_text(std::uint8_t error);

// Feeds bytes in any chunks; calls `on_status` for each status packet whose CRC holds (params
// unstuffed), and resyncs on the next header after garbage or a bad CRC. `on_instruction`, when
// set, receives instruction packets instead (the emulator's side).
class PacketParser {
 public:
  using Handler = std::function<void(const Status&, std::uint8_t inst)>;
  explicit PacketParser(Handler on_packet) : on_packet_(std::move(on_packet)) {}
  void feed(const std::uint8_t* data, std::size_t size);
  // Forgets a partly received frame: a reopened port starts afresh. The counters stay.
  void discard() { have_ = 0; }
  std::uint64_t packets() const { return packets_; }
  std::uint64_t crc_errors() const { return crc_errors_; }
  std::uint64_t garbage_bytes() const { return garbage_; }

 private:
  void drain();
  void drop(std::size_t n);
  Handler on_packet_;
  std::array<std::uint8_t, 512> buf_{};
  std::size_t have_ = 0;
  std::uint64_t packets_ = 0, crc_errors_ = 0, garbage_ = 0;
};

}  // namespace facetrack::base_tilt_driver::dynamixel

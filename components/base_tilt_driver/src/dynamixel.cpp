#include "facetrack/base_tilt_driver/dynamixel.h"

#include <cstring>

namespace facetrack::base_tilt_driver::dynamixel {
namespace {

Packet finish(std::uint8_t id, std::uint8_t inst, const std::uint8_t* params, std::size_t n, std::uint8_t error,
              bool is_status) {
  Packet p;
  std::uint8_t* b = p.bytes.data();
  b[0] = 0xFF, b[1] = 0xFF, b[2] = 0xFD, b[3] = 0x00, b[4] = id;
  std::size_t at = 7;
  b[at++] = inst;
  if (is_status) b[at++] = error;
  // Stuffing covers INST onward: count FF FF FD runs across the instruction/error bytes too.
  for (std::size_t i = 0; i < n && at + 4 < p.bytes.size(); ++i) {
    b[at++] = params[i];
    if (at >= 11 && b[at - 3] == 0xFF && b[at - 2] == 0xFF && b[at - 1] == 0xFD) b[at++] = 0xFD;
  }
  const std::size_t len = at - 7 + 2;
  b[5] = static_cast<std::uint8_t>(len & 0xFF);
  b[6] = static_cast<std::uint8_t>(len >> 8);
  const std::uint16_t crc = crc16(b, at);
  b[at++] = static_cast<std::uint8_t>(crc & 0xFF);
  b[at++] = static_cast<std::uint8_t>(crc >> 8);
  p.size = at;
  return p;
}

}  // namespace

std::uint16_t crc16(const std::uint8_t* data, std::size_t size) {
  std::uint16_t crc = 0;
  for (std::size_t i = 0; i < size; ++i) {
    crc = static_cast<std::uint16_t>(crc ^ (data[i] << 8));
    for (int bit = 0; bit < 8; ++bit) crc = static_cast<std::uint16_t>((crc & 0x8000) ? (crc << 1) ^ 0x8005 : crc << 1);
  }
  return crc;
}

Packet instruction(std::uint8_t id, std::uint8_t inst, const std::uint8_t* params, std::size_t n) {
  return finish(id, inst, params, n, 0, false);
}
Packet status(std::uint8_t id, std::uint8_t error, const std::uint8_t* params, std::size_t n) {
  return finish(id, kStatus, params, n, error, true);
}
Packet ping(std::uint8_t id) { return instruction(id, kPing, nullptr, 0); }

Packet read(std::uint8_t id, std::uint16_t address, std::uint16_t length) {
  const std::uint8_t p[4] = {static_cast<std::uint8_t>(address & 0xFF), static_cast<std::uint8_t>(address >> 8),
                             static_cast<std::uint8_t>(length & 0xFF), static_cast<std::uint8_t>(length >> 8)};
  return instruction(id, kRead, p, 4);
}

Packet write(std::uint8_t id, std::uint16_t address, const std::uint8_t* data, std::size_t n) {
  std::uint8_t p[66] = {static_cast<std::uint8_t>(address & 0xFF), static_cast<std::uint8_t>(address >> 8)};
  const std::size_t m = n > 64 ? 64 : n;
  std::memcpy(p + 2, data, m);
  return instruction(id, kWrite, p, m + 2);
}

Packet write_u8(std::uint8_t id, std::uint16_t address, std::uint8_t value) { return write(id, address, &value, 1); }

Packet write_i32(std::uint8_t id, std::uint16_t address, std::int32_t value) {
  const auto u = static_cast<std::uint32_t>(value);
  const std::uint8_t d[4] = {static_cast<std::uint8_t>(u), static_cast<std::uint8_t>(u >> 8),
                             static_cast<std::uint8_t>(u >> 16), static_cast<std::uint8_t>(u >> 24)};
  return write(id, address, d, 4);
}

std::int32_t Status::i32(std::size_t at) const {
  if (at + 4 > size) return 0;
  return static_cast<std::int32_t>(
      static_cast<std::uint32_t>(params[at]) | (static_cast<std::uint32_t>(params[at + 1]) << 8) |
      (static_cast<std::uint32_t>(params[at + 2]) << 16) | (static_cast<std::uint32_t>(params[at + 3]) << 24));
}

const char* error_text(std::uint8_t error) {
  switch (error & 0x7F) {
    case 0:
      return (error & 0x80) ? "hardware alert" : "ok";
    case 1:
      return "result fail";
    case 2:
      return "instruction error";
    case 3:
      return "CRC error";
    case 4:
      return "data range error";
    case 5:
      return "data length error";
    case 6:
      return "data limit error";
    case 7:
      return "access error";
    default:
      return "unknown error";
  }
}

void PacketParser::feed(const std::uint8_t* data, std::size_t size) {
  for (std::size_t k = 0; k < size; ++k) {
    if (have_ == buf_.size()) drop(1), ++garbage_;
    buf_[have_++] = data[k];
    drain();
  }
}

void PacketParser::drop(std::size_t n) {
  std::memmove(buf_.data(), buf_.data() + n, have_ - n);
  have_ -= n;
}

void PacketParser::drain() {
  static constexpr std::uint8_t kHeader[4] = {0xFF, 0xFF, 0xFD, 0x00};
  while (have_ > 0) {
    // The header, byte by byte: anything that cannot start it is garbage.
    std::size_t match = 0;
    while (match < 4 && match < have_ && buf_[match] == kHeader[match]) ++match;
    if (match < 4 && match < have_) {
      drop(1);
      ++garbage_;
      continue;
    }
    if (have_ < 7) return;
    const std::size_t len = static_cast<std::size_t>(buf_[5]) | (static_cast<std::size_t>(buf_[6]) << 8);
    if (len < 3 || len + 7 > buf_.size()) {  // no room for INST and CRC, or longer than we hold
      drop(1);
      ++crc_errors_;
      continue;
    }
    const std::size_t total = 7 + len;
    if (have_ < total) return;
    const std::uint16_t crc = crc16(buf_.data(), total - 2);
    if ((crc & 0xFF) != buf_[total - 2] || (crc >> 8) != buf_[total - 1]) {
      drop(1);
      ++crc_errors_;
      continue;
    }
    Status s;
    s.id = buf_[4];
    const std::uint8_t inst = buf_[7];
    for (std::size_t i = 8; i < total - 2; ++i) {
      // Stuffing: in the raw bytes from INST on, an FD after FF FF FD was added by the sender.
      if (i >= 11 && buf_[i] == 0xFD && buf_[i - 1] == 0xFD && buf_[i - 2] == 0xFF && buf_[i - 3] == 0xFF) continue;
      if (i == 8 && inst == kStatus) {
        s.error = buf_[i];
        continue;
      }
      if (s.size < s.params.size()) s.params[s.size++] = buf_[i];
    }
    drop(total);
    ++packets_;
    on_packet_(s, inst);
  }
}

}  // namespace facetrack::base_tilt_driver::dynamixel

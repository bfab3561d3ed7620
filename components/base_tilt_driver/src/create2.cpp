#include "facetrack/base_tilt_driver/create2.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace facetrack::base_tilt_driver::create2 {

std::array<std::uint8_t, 5> drive_direct(int right_mm_s, int left_mm_s) {
  const auto r = static_cast<std::uint16_t>(static_cast<std::int16_t>(std::clamp(right_mm_s, -kMaxSpeed, kMaxSpeed)));
  const auto l = static_cast<std::uint16_t>(static_cast<std::int16_t>(std::clamp(left_mm_s, -kMaxSpeed, kMaxSpeed)));
  return {kDriveDirect, static_cast<std::uint8_t>(r >> 8), static_cast<std::uint8_t>(r & 0xFF),
          static_cast<std::uint8_t>(l >> 8), static_cast<std::uint8_t>(l & 0xFF)};
}

std::array<std::uint8_t, 6> stream_request() {
  return {kStream, 4, kPacketLeftCount, kPacketRightCount, kPacketOiMode, kPacketBumps};
}

int packet_size(std::uint8_t id) {
  switch (id) {
    case 7:
    case 8:
    case 9:
    case 10:
    case 11:
    case 12:
    case 13:
    case 14:
    case 15:
    case 16:
    case 17:
    case 18:
    case 21:
    case 24:
    case 32:
    case 34:
    case 35:
    case 36:
    case 37:
    case 38:
    case 45:
    case 52:
    case 53:
    case 58:
      return 1;
    case 19:
    case 20:
    case 22:
    case 23:
    case 25:
    case 26:
    case 27:
    case 28:
    case 29:
    case 30:
    case 31:
    case 33:
    case 39:
    case 40:
    case 41:
    case 42:
    case 43:
    case 44:
    case 46:
    case 47:
    case 48:
    case 49:
    case 50:
    case 51:
    case 54:
    case 55:
    case 56:
    case 57:
      return 2;
    default:
      return 0;
  }
}

void StreamParser::feed(const std::uint8_t* data, std::size_t size) {
  for (std::size_t k = 0; k < size; ++k) {
    if (have_ == buf_.size()) {  // cannot happen with a valid length byte; stay safe anyway
      have_ = 0;
      ++garbage_;
    }
    buf_[have_++] = data[k];
    drain();
  }
}

void StreamParser::drain() {
  while (have_ > 0) {
    if (buf_[0] != kFrameHeader) {
      drop(1);
      ++garbage_;
      continue;
    }
    if (have_ < 2) return;
    const std::size_t total = static_cast<std::size_t>(buf_[1]) + 3;
    if (have_ < total) return;
    SensorFrame f;
    if (parse(total, f)) {
      drop(total);
      ++frames_;
      on_frame_(f);
    } else {
      // The header may have been a data byte: drop it alone and look for the next one.
      ++checksum_errors_;
      drop(1);
    }
  }
}

void StreamParser::drop(std::size_t n) {
  std::memmove(buf_.data(), buf_.data() + n, have_ - n);
  have_ -= n;
}

bool StreamParser::parse(std::size_t total, SensorFrame& f) const {
  std::uint8_t sum = 0;
  for (std::size_t i = 0; i < total; ++i) sum = static_cast<std::uint8_t>(sum + buf_[i]);
  if (sum != 0) return false;
  bool have_left = false, have_right = false;
  std::size_t i = 2;
  const std::size_t end = total - 1;  // the checksum
  while (i < end) {
    const std::uint8_t id = buf_[i++];
    const int n = packet_size(id);
    if (n == 0 || i + static_cast<std::size_t>(n) > end) return false;
    const std::uint16_t value = n == 1 ? buf_[i] : static_cast<std::uint16_t>((buf_[i] << 8) | buf_[i + 1]);
    if (id == kPacketLeftCount) {
      f.left_count = value;
      have_left = true;
    }
    if (id == kPacketRightCount) {
      f.right_count = value;
      have_right = true;
    }
    if (id == kPacketOiMode) {
      f.oi_mode = static_cast<std::uint8_t>(value);
      f.has_mode = true;
    }
    if (id == kPacketBumps) {
      f.bumps_wheeldrops = static_cast<std::uint8_t>(value);
      f.has_bumps = true;
    }
    i += static_cast<std::size_t>(n);
  }
  f.has_counts = have_left && have_right;
  return true;
}

void Odometry::update(std::uint16_t left, std::uint16_t right) {
  if (!started_) {
    left_ = left;
    right_ = right;
    started_ = true;
    return;
  }
  const auto dl_counts = static_cast<std::int16_t>(static_cast<std::uint16_t>(left - left_));
  const auto dr_counts = static_cast<std::int16_t>(static_cast<std::uint16_t>(right - right_));
  left_ = left;
  right_ = right;
  const double dl = dl_counts * kMmPerCount * 1e-3, dr = dr_counts * kMmPerCount * 1e-3;
  const double ds = (dl + dr) / 2.0, dth = (dr - dl) / wheel_base_;
  pose_.z += ds * std::cos(pose_.theta + dth / 2.0);
  pose_.x += ds * std::sin(pose_.theta + dth / 2.0);
  pose_.theta += dth;
}

}  // namespace facetrack::base_tilt_driver::create2

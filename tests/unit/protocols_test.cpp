// The hardware protocols against the specs' own bytes, and the parsers against garbage.
// Create 2 Open Interface (2016) and Dynamixel Protocol 2.0 (ROBOTIS e-Manual).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "facetrack/base_tilt_driver/create2.h"
#include "facetrack/base_tilt_driver/dynamixel.h"

namespace c2 = facetrack::base_tilt_driver::create2;
namespace dx = facetrack::base_tilt_driver::dynamixel;

namespace {

std::vector<std::uint8_t> bytes(const dx::Packet& p) { return {p.data(), p.data() + p.size}; }

TEST(Create2Golden, DriveDirectRightPlus200LeftMinus200) {
  const auto b = c2::drive_direct(200, -200);
  EXPECT_EQ(std::vector<std::uint8_t>(b.begin(), b.end()), (std::vector<std::uint8_t>{0x91, 0x00, 0xC8, 0xFF, 0x38}));
  const auto clamped = c2::drive_direct(900, -900);  // beyond ±500 mm/s
  EXPECT_EQ(std::vector<std::uint8_t>(clamped.begin(), clamped.end()),
            (std::vector<std::uint8_t>{0x91, 0x01, 0xF4, 0xFE, 0x0C}));
}

TEST(Create2Golden, TheSpecsStreamFrameParsesWithItsChecksum) {
  int frames = 0;
  c2::StreamParser parser([&](const c2::SensorFrame&) { ++frames; });
  const std::uint8_t frame[] = {19, 5, 29, 2, 25, 13, 0, 163};
  parser.feed(frame, sizeof frame);
  EXPECT_EQ(frames, 1);
  EXPECT_EQ(parser.checksum_errors(), 0u);
  std::uint8_t bad[sizeof frame];
  std::copy(frame, frame + sizeof frame, bad);
  bad[7] = 164;
  parser.feed(bad, sizeof bad);
  EXPECT_EQ(frames, 1);
  EXPECT_EQ(parser.checksum_errors(), 1u);
}

TEST(Create2, EncodersAndModeFromAStreamFrame) {
  c2::SensorFrame got;
  c2::StreamParser parser([&](const c2::SensorFrame& f) { got = f; });
  // 19 n 43 Lhi Llo 44 Rhi Rlo 35 mode 7 bumps cs
  std::vector<std::uint8_t> f{19, 10, 43, 0x12, 0x34, 44, 0xFF, 0xFE, 35, 2, 7, 1};
  std::uint8_t sum = 0;
  for (auto b : f) sum = static_cast<std::uint8_t>(sum + b);
  f.push_back(static_cast<std::uint8_t>(-sum));
  parser.feed(f.data(), f.size());
  ASSERT_TRUE(got.has_counts);
  EXPECT_EQ(got.left_count, 0x1234);
  EXPECT_EQ(got.right_count, 0xFFFE);
  EXPECT_EQ(got.oi_mode, 2);
  EXPECT_EQ(got.bumps_wheeldrops, 1);
}

TEST(Create2, OdometryHandlesEncoderWrapAround) {
  c2::Odometry odo;
  odo.update(65530, 65530);
  odo.update(5, 5);  // +11 counts each, through the wrap
  EXPECT_NEAR(odo.pose().z, 11 * c2::kMmPerCount * 1e-3, 1e-12);
  EXPECT_NEAR(odo.pose().theta, 0.0, 1e-12);
  odo.update(0, 10);  // left -5, right +5: a turn to the left
  EXPECT_NEAR(odo.pose().theta, 10 * c2::kMmPerCount * 1e-3 / c2::kWheelBase, 1e-12);
}

TEST(DynamixelGolden, Ping) {
  EXPECT_EQ(bytes(dx::ping(1)),
            (std::vector<std::uint8_t>{0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x03, 0x00, 0x01, 0x19, 0x4E}));
}

TEST(DynamixelGolden, ReadPresentPosition) {
  EXPECT_EQ(
      bytes(dx::read(1, dx::kPresentPosition, 4)),
      (std::vector<std::uint8_t>{0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x07, 0x00, 0x02, 0x84, 0x00, 0x04, 0x00, 0x1D, 0x15}));
}

TEST(DynamixelGolden, WriteGoalVelocityPlusAndMinus200) {
  EXPECT_EQ(bytes(dx::write_i32(1, dx::kGoalVelocity, 200)),
            (std::vector<std::uint8_t>{0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x09, 0x00, 0x03, 0x68, 0x00, 0xC8, 0x00, 0x00,
                                       0x00, 0xDD, 0x09}));
  EXPECT_EQ(bytes(dx::write_i32(1, dx::kGoalVelocity, -200)),
            (std::vector<std::uint8_t>{0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x09, 0x00, 0x03, 0x68, 0x00, 0x38, 0xFF, 0xFF,
                                       0xFF, 0xF4, 0x45}));
}

TEST(DynamixelGolden, WriteAcknowledgementParses) {
  const std::vector<std::uint8_t> ack{0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x04, 0x00, 0x55, 0x00, 0xA1, 0x0C};
  EXPECT_EQ(bytes(dx::status(1, 0, nullptr, 0)), ack);
  int seen = 0;
  dx::PacketParser parser([&](const dx::Status& s, std::uint8_t inst) {
    ++seen;
    EXPECT_EQ(inst, dx::kStatus);
    EXPECT_EQ(s.id, 1);
    EXPECT_EQ(s.error, 0);
    EXPECT_EQ(s.size, 0u);
  });
  parser.feed(ack.data(), ack.size());
  EXPECT_EQ(seen, 1);
}

TEST(Dynamixel, StuffingRoundTripsAPayloadContainingTheHeader) {
  const std::uint8_t data[] = {0xFF, 0xFF, 0xFD, 0x01, 0xFF, 0xFF, 0xFD, 0xFD};
  const dx::Packet p = dx::write(1, 200, data, sizeof data);
  const std::vector<std::uint8_t> b = bytes(p);
  // Two FF FF FD runs in the payload, each stuffed with an FD: LEN = 2 + 8 + 2 + 3.
  EXPECT_EQ(b[5] | (b[6] << 8), 15);
  int seen = 0;
  dx::PacketParser parser([&](const dx::Status& s, std::uint8_t inst) {
    ++seen;
    EXPECT_EQ(inst, dx::kWrite);
    ASSERT_EQ(s.size, 2u + sizeof data);
    for (std::size_t i = 0; i < sizeof data; ++i) EXPECT_EQ(s.params[2 + i], data[i]) << i;
  });
  parser.feed(b.data(), b.size());
  EXPECT_EQ(seen, 1);
  EXPECT_EQ(parser.crc_errors(), 0u);
}

TEST(Dynamixel, StatusWithPositionAndErrorByte) {
  const std::int32_t position = -123456;
  const auto u = static_cast<std::uint32_t>(position);
  const std::uint8_t p[4] = {static_cast<std::uint8_t>(u), static_cast<std::uint8_t>(u >> 8),
                             static_cast<std::uint8_t>(u >> 16), static_cast<std::uint8_t>(u >> 24)};
  const dx::Packet st = dx::status(3, 0x80 | 4, p, 4);
  dx::Status got;
  dx::PacketParser parser([&](const dx::Status& s, std::uint8_t) { got = s; });
  parser.feed(st.data(), st.size);
  EXPECT_EQ(got.id, 3);
  EXPECT_EQ(got.i32(), position);
  EXPECT_EQ(got.error & 0x7F, 4);
  EXPECT_STREQ(dx::error_text(got.error), "data range error");
}

// 10^5 random chunks through each parser, with valid packets spliced in: no crash, every valid
// packet after garbage is found again (resync), and garbage is counted.
TEST(ParsersFuzz, RandomChunksNeverCrashAndValidPacketsAreRecovered) {
  std::mt19937_64 rng(77);
  std::uniform_int_distribution<int> byte(0, 255), len(0, 40), coin(0, 9);
  const std::uint8_t c2_frame[] = {19, 5, 29, 2, 25, 13, 0, 163};
  const dx::Packet dx_packet = dx::status(1, 0, nullptr, 0);
  std::uint64_t c2_frames = 0, dx_packets = 0, c2_spliced = 0, dx_spliced = 0;
  // What reaches RobotState: odometry from every frame's encoders, φ from every status.
  c2::Odometry odometry;
  c2::StreamParser c2p([&](const c2::SensorFrame& f) {
    ++c2_frames;
    if (f.has_counts) odometry.update(f.left_count, f.right_count);
    ASSERT_TRUE(std::isfinite(odometry.pose().z) && std::isfinite(odometry.pose().x) &&
                std::isfinite(odometry.pose().theta));
    ASSERT_LE(f.oi_mode, 255);
  });
  dx::PacketParser dxp([&](const dx::Status& s, std::uint8_t) {
    ++dx_packets;
    ASSERT_LE(s.size, s.params.size());
    const double phi = s.i32(4) * dx::kRadPerPulse, w = s.i32(0) * dx::kVelocityUnit;
    ASSERT_TRUE(std::isfinite(phi) && std::abs(phi) <= 2.2e9 * dx::kRadPerPulse);  // int32 pulses
    ASSERT_TRUE(std::isfinite(w));
  });
  std::vector<std::uint8_t> chunk;
  for (int n = 0; n < 100000; ++n) {
    chunk.resize(static_cast<std::size_t>(len(rng)));
    for (auto& b : chunk) b = static_cast<std::uint8_t>(byte(rng));
    c2p.feed(chunk.data(), chunk.size());
    dxp.feed(chunk.data(), chunk.size());
    if (coin(rng) == 0) {
      // A clean gap the size of the longest frame lets any half-read garbage frame complete.
      std::vector<std::uint8_t> pad(520, 0x00);  // longer than either parser can hold
      c2p.feed(pad.data(), pad.size());
      dxp.feed(pad.data(), pad.size());
      const std::uint64_t before_c2 = c2_frames, before_dx = dx_packets;
      c2p.feed(c2_frame, sizeof c2_frame);
      dxp.feed(dx_packet.data(), dx_packet.size);
      ++c2_spliced;
      ++dx_spliced;
      ASSERT_GE(c2_frames, before_c2 + 1) << "chunk " << n;
      ASSERT_GE(dx_packets, before_dx + 1) << "chunk " << n;
    }
  }
  EXPECT_GT(c2_spliced, 5000u);
  EXPECT_GT(c2p.garbage_bytes(), 100000u);
  EXPECT_GT(dxp.garbage_bytes(), 100000u);
}

}  // namespace

// The create2 backend against the Create 2 emulator on a real pseudo-terminal: the bytes cross a
// tty exactly as they would to a USB serial adapter.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>

#include "facetrack/base_tilt_driver/create2_base.h"
#include "facetrack/emulators/create2_emulator.h"
#include "test_support.h"

namespace bd = facetrack::base_tilt_driver;
namespace em = facetrack::emulators;

namespace {

bd::Create2Config config_for(const em::Create2Emulator& robot) {
  bd::Create2Config c;
  c.port = robot.port();
  return c;
}

// Reads until `done` holds or 5 s pass; the reads themselves wait on the port.
template <class Pred>
bool read_until(bd::Create2Base& base, bd::BaseReading& r, Pred done) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (std::chrono::steady_clock::now() < deadline) {
    if (!base.read(r)) return false;
    if (done(r)) return true;
  }
  return false;
}

TEST(Create2Backend, StartsInSafeModeWithItsStreamRunning) {
  em::Create2Emulator robot;
  bd::Create2Base base(config_for(robot));
  base.configure();
  EXPECT_EQ(robot.oi_mode(), 2);
  EXPECT_TRUE(robot.streaming());
  EXPECT_GE(base.frames(), 1u);
}

TEST(Create2Backend, DrivesAndFollowsItsOdometry) {
  em::Create2Emulator robot;
  bd::Create2Base base(config_for(robot));
  base.configure();
  base.write(0.1, 0.1);
  ASSERT_TRUE(robot.wait_for_drive(100, 100, std::chrono::seconds(5)));
  bd::BaseReading r;
  ASSERT_TRUE(read_until(base, r, [](const bd::BaseReading& s) { return s.pose.z >= 0.03; }));
  EXPECT_NEAR(r.pose.theta, 0.0, 1e-9);
  EXPECT_NEAR(r.pose.x, 0.0, 1e-9);
  // A spin: right forward, left back.
  base.write(-0.1, 0.1);
  const double theta0 = r.pose.theta;
  ASSERT_TRUE(read_until(base, r, [&](const bd::BaseReading& s) { return s.pose.theta - theta0 > 0.2; }));
}

TEST(Create2Backend, ABumpStopsTheBase) {
  em::Create2Emulator robot;
  bd::Create2Base base(config_for(robot));
  base.configure();
  base.write(0.2, 0.2);
  robot.set_bump(true);
  bd::BaseReading r;
  ASSERT_TRUE(read_until(base, r, [](const bd::BaseReading& s) { return s.safety_stop; }));
  EXPECT_EQ(r.event, "bump");
  EXPECT_TRUE(robot.wait_for_drive(0, 0, std::chrono::seconds(5))) << "the base sent no zero";
  base.write(0.2, 0.2);  // refused while the event holds: zero goes out instead
  EXPECT_TRUE(robot.wait_for_drive(0, 0, std::chrono::seconds(5)));
  EXPECT_EQ(robot.drives().back().right_mm_s, 0);
}

TEST(Create2Backend, AWheelDropInSafeModeIsASafetyStop) {
  em::Create2Emulator robot;
  bd::Create2Base base(config_for(robot));
  base.configure();
  robot.set_wheel_drop(true);
  bd::BaseReading r;
  ASSERT_TRUE(read_until(base, r, [](const bd::BaseReading& s) { return s.safety_stop; }));
  EXPECT_EQ(r.event, "wheel drop");
}

TEST(Create2Backend, GarbageAndBadChecksumsAreCountedAndSkipped) {
  em::Create2Emulator robot;
  bd::Create2Base base(config_for(robot));
  base.configure();
  robot.inject_garbage(200);
  robot.corrupt_next_frame();
  bd::BaseReading r;
  const std::uint64_t frames = base.frames();
  ASSERT_TRUE(read_until(base, r, [&](const bd::BaseReading&) { return base.frames() > frames + 20; }));
  EXPECT_GT(base.garbage_bytes(), 0u);
  EXPECT_GE(base.checksum_errors(), 1u);
  EXPECT_FALSE(r.safety_stop) << "garbage must not look like a bump";
}

TEST(Create2Backend, AnUnpluggedRobotIsNoticed) {
  const std::string link = facetrack::test::fresh_dir("pty") + "/create2";
  em::Create2Emulator robot(link);
  bd::Create2Base base(config_for(robot));
  base.configure();
  robot.unplug();
  bd::BaseReading r;
  bool gone = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (!gone && std::chrono::steady_clock::now() < deadline) gone = !base.read(r);
  EXPECT_TRUE(gone);
  robot.replug();
  bd::Create2Base again(config_for(robot));
  again.configure();  // the same path works once it is back
  EXPECT_EQ(robot.oi_mode(), 2);
}

TEST(Create2Backend, DeactivateSendsZeroThenStop) {
  em::Create2Emulator robot;
  bd::Create2Base base(config_for(robot));
  base.configure();
  base.write(0.1, -0.1);
  base.deactivate();
  EXPECT_TRUE(robot.wait_for_mode(0, std::chrono::seconds(5)));
  EXPECT_EQ(robot.drives().back().right_mm_s, 0);
  EXPECT_EQ(robot.drives().back().left_mm_s, 0);
}

TEST(Create2Backend, AMissingPortOrWrongBaudIsOneLineNamingThePort) {
  bd::Create2Config c;
  c.port = "/nonexistent/ttyUSB9";
  try {
    bd::Create2Base(c).configure();
    FAIL() << "no error";
  } catch (const bd::SerialError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/ttyUSB9: Create 2 base: no such serial port");
  }
  em::Create2Emulator robot;
  c.port = robot.port();
  c.baud = 12345;
  try {
    bd::Create2Base(c).configure();
    FAIL() << "no error";
  } catch (const bd::SerialError& e) {
    EXPECT_EQ(std::string(e.what()), robot.port() + ": Create 2 base: unsupported baud rate 12345");
  }
}

}  // namespace

// The create2 backend against the Create 2 emulator on a real pseudo-terminal: the bytes cross a
// tty exactly as they would to a USB serial adapter.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>

#include "facetrack/base_tilt_driver/create2_base.h"
#include "facetrack/base_tilt_driver/dynamixel_tilt.h"
#include "facetrack/emulators/create2_emulator.h"
#include "facetrack/emulators/dynamixel_emulator.h"
#include "test_support.h"

namespace bd = facetrack::base_tilt_driver;
namespace em = facetrack::emulators;
namespace ft = facetrack::test;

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
    if (!base.read(0, r)) return false;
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

// One driver per device: a second process opening the port (another deployment's driver) is
// refused with one line, and the first keeps it; reconfiguring (a reconnection) is not refused.
TEST(Create2Backend, ASecondOpenOfThePortIsRefused) {
  em::Create2Emulator robot;
  bd::Create2Base first(config_for(robot));
  first.configure();
  first.configure();  // a reconnection reopens it
  bd::Create2Base second(config_for(robot));
  EXPECT_EQ(ft::error_of([&] { second.configure(); }),
            robot.port() + ": Create 2 base: in use by another process (another driver on this device?)");
  first.deactivate();
  EXPECT_TRUE(robot.wait_for_drive(0, 0, std::chrono::seconds(2))) << "the first still drives it";
}

TEST(Create2Backend, DrivesAndFollowsItsOdometry) {
  em::Create2Emulator robot;
  bd::Create2Base base(config_for(robot));
  base.configure();
  const auto before = std::chrono::system_clock::now();
  base.write(0, 0.1, 0.1);
  ASSERT_TRUE(robot.wait_for_drive(100, 100, std::chrono::seconds(5)));
  // Its log (facetrack emulate --log) has the Drive Direct, stamped on the system clock.
  const std::string log = robot.log_csv();
  EXPECT_EQ(log.rfind("received_ns,right_mm_s,left_mm_s\n", 0), 0u) << log;
  const std::string last = log.substr(log.rfind('\n', log.size() - 2) + 1);
  EXPECT_EQ(last.substr(last.find(',')), ",100,100\n") << log;
  const long long at = std::stoll(last.substr(0, last.find(',')));
  EXPECT_GE(at, std::chrono::duration_cast<std::chrono::nanoseconds>(before.time_since_epoch()).count());
  bd::BaseReading r;
  ASSERT_TRUE(read_until(base, r, [](const bd::BaseReading& s) { return s.pose.z >= 0.03; }));
  EXPECT_NEAR(r.v_left, 0.1, 0.04) << "measured from the encoders";
  EXPECT_NEAR(r.v_right, 0.1, 0.04);
  EXPECT_NEAR(r.pose.theta, 0.0, 1e-9);
  EXPECT_NEAR(r.pose.x, 0.0, 1e-9);
  // A spin: right forward, left back.
  base.write(0, -0.1, 0.1);
  const double theta0 = r.pose.theta;
  ASSERT_TRUE(read_until(base, r, [&](const bd::BaseReading& s) { return s.pose.theta - theta0 > 0.2; }));
}

TEST(Create2Backend, ABumpStopsTheBase) {
  em::Create2Emulator robot;
  bd::Create2Base base(config_for(robot));
  base.configure();
  base.write(0, 0.2, 0.2);
  robot.set_bump(true);
  bd::BaseReading r;
  ASSERT_TRUE(read_until(base, r, [](const bd::BaseReading& s) { return s.safety_stop; }));
  EXPECT_EQ(r.event, "bump");
  EXPECT_TRUE(robot.wait_for_drive(0, 0, std::chrono::seconds(5))) << "the base sent no zero";
  base.write(0, 0.2, 0.2);  // refused while the event holds: zero goes out instead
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
  while (!gone && std::chrono::steady_clock::now() < deadline) gone = !base.read(0, r);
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
  base.write(0, 0.1, -0.1);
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

namespace dx = facetrack::base_tilt_driver::dynamixel;

bd::DynamixelConfig servo_config(const em::DynamixelEmulator& servo) {
  bd::DynamixelConfig c;
  c.port = servo.port();
  return c;
}

TEST(DynamixelBackend, ConfigureSetsVelocityModeTorqueAndArmsTheBusWatchdog) {
  em::DynamixelEmulator servo;
  bd::DynamixelTilt tilt(servo_config(servo));
  tilt.configure();
  EXPECT_EQ(servo.reg8(dx::kOperatingMode), dx::kVelocityMode);
  EXPECT_EQ(servo.reg8(dx::kTorqueEnable), 1);
  EXPECT_EQ(servo.reg8(dx::kBusWatchdog), 5) << "100 ms in 20 ms units";
}

TEST(DynamixelBackend, GoalVelocityMovesTheTiltAndIsReadBack) {
  em::DynamixelEmulator servo;
  bd::DynamixelTilt tilt(servo_config(servo));
  tilt.configure();
  double phi0 = 0, w = 0;
  ASSERT_TRUE(tilt.read(0, phi0, w));
  EXPECT_NEAR(phi0, 0.0, 1e-3) << "position 2048 is level";
  ASSERT_TRUE(tilt.write(0, 0.2, phi0));
  EXPECT_TRUE(servo.wait_for_goal(8, std::chrono::seconds(5))) << "0.2 rad/s is 8 units of 0.229 rpm";
  double phi = phi0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (phi - phi0 < 0.02 && std::chrono::steady_clock::now() < deadline) ASSERT_TRUE(tilt.read(0, phi, w));
  EXPECT_GT(phi - phi0, 0.02);
  EXPECT_NEAR(w, 8 * dx::kVelocityUnit, 1e-9);
}

TEST(DynamixelBackend, TheBusWatchdogStopsTheServoWhenTheHostFallsSilent) {
  em::DynamixelEmulator servo;
  bd::DynamixelTilt tilt(servo_config(servo));
  tilt.configure();
  ASSERT_TRUE(tilt.write(0, 0.3, 0.0));
  ASSERT_TRUE(servo.wait_for_trip(std::chrono::seconds(5)));  // no packet for 100 ms
  EXPECT_EQ(servo.reg32(dx::kGoalVelocity), 0);
  EXPECT_FALSE(tilt.write(0, 0.3, 0.0)) << "goal writes are refused until the watchdog is cleared";
  EXPECT_FALSE(servo.goal_writes().back().accepted);
}

TEST(DynamixelBackend, TheTiltLimitHoldsInSoftware) {
  em::DynamixelEmulator servo;
  bd::DynamixelConfig c = servo_config(servo);
  bd::DynamixelTilt tilt(c);
  tilt.configure();
  ASSERT_TRUE(tilt.write(0, 0.3, c.tilt_max));
  EXPECT_TRUE(servo.wait_for_goal(0, std::chrono::seconds(5)));
  ASSERT_TRUE(tilt.write(0, -0.3, c.tilt_max));  // away from the limit is fine
  EXPECT_TRUE(servo.wait_for_goal(-13, std::chrono::seconds(5)));
}

TEST(DynamixelBackend, ASilentServoOrWrongIdIsOneLineNamingPortAndServo) {
  em::DynamixelEmulator servo;
  servo.set_mute(true);
  bd::DynamixelConfig c = servo_config(servo);
  try {
    bd::DynamixelTilt(c).configure();
    FAIL() << "no error";
  } catch (const bd::SerialError& e) {
    EXPECT_EQ(std::string(e.what()),
              c.port + ": Dynamixel ID 1: no answer to Ping at 57600 baud (wrong ID or baud rate?)");
  }
  servo.set_mute(false);
  c.id = 2;
  try {
    bd::DynamixelTilt(c).configure();
    FAIL() << "no error";
  } catch (const bd::SerialError& e) {
    EXPECT_EQ(std::string(e.what()),
              c.port + ": Dynamixel ID 2: no answer to Ping at 57600 baud (wrong ID or baud rate?)");
  }
}

TEST(DynamixelBackend, GarbageAndBadCrcsAreCountedAndTheNextReadWorks) {
  em::DynamixelEmulator servo;
  bd::DynamixelTilt tilt(servo_config(servo));
  tilt.configure();
  servo.inject_garbage(300);
  servo.corrupt_next_status();
  double phi = 0, w = 0;
  EXPECT_FALSE(tilt.read(0, phi, w)) << "the corrupted answer is dropped";
  EXPECT_TRUE(tilt.read(0, phi, w));
  EXPECT_GT(tilt.garbage_bytes(), 0u);
  EXPECT_GE(tilt.crc_errors(), 1u);
}

TEST(DynamixelBackend, AServoThatStopsAnsweringCountsAsGone) {
  em::DynamixelEmulator servo;
  bd::DynamixelTilt tilt(servo_config(servo));
  tilt.configure();
  double phi = 0, w = 0;
  ASSERT_TRUE(tilt.read(0, phi, w));
  servo.set_mute(true);
  EXPECT_FALSE(tilt.read(0, phi, w));
  EXPECT_FALSE(tilt.write(0, 0.1, 0.0));
}

TEST(DynamixelBackend, AnUnpluggedServoIsNoticed) {
  em::DynamixelEmulator servo;
  bd::DynamixelTilt tilt(servo_config(servo));
  tilt.configure();
  servo.unplug();
  double phi = 0, w = 0;
  EXPECT_FALSE(tilt.read(0, phi, w));
}

// A second emulator on the same link is refused, and leaves the first one's link in place.
TEST(Emulator, NeverTakesOverAnotherEmulatorsLink) {
  const std::string link = ft::fresh_dir("link") + "/create2";
  em::Create2Emulator first(link);
  const std::string target = std::filesystem::read_symlink(link).string();
  EXPECT_EQ(
      ft::error_of([&] { em::Create2Emulator second(link); }),
      link + ": already the port of another emulator (" + target + "); stop that one first, or give another --link");
  EXPECT_EQ(std::filesystem::read_symlink(link).string(), target) << "the first one's link is untouched";
  bd::Create2Base base(config_for(first));
  EXPECT_NO_THROW(base.configure()) << "and still reaches the first emulator";
}

}  // namespace

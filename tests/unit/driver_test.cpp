// The driver core: the sim backend integrates (1), and the watchdog stops the robot when commands
// stop arriving, as a Create 2 (which keeps its last command forever) would not.
#include <gtest/gtest.h>

#include <cmath>

#include "facetrack/base_tilt_driver/driver.h"

namespace bd = facetrack::base_tilt_driver;

namespace {

constexpr std::int64_t kMs = 1000000;

TEST(SimBaseTilt, IntegratesWheelSpeedsIntoPoseAndTilt) {
  bd::SimBaseTilt sim(0.40, {});
  bd::HardwareState st;
  sim.read(0, st);
  sim.write(0, {0.1, 0.1, 0.05});
  sim.read(1000 * kMs, st);
  EXPECT_NEAR(st.pose.z, 0.1, 1e-12);
  EXPECT_NEAR(st.pose.x, 0.0, 1e-12);
  EXPECT_NEAR(st.pose.phi, 0.05, 1e-12);
  sim.write(1000 * kMs, {-0.1, 0.1, 0.0});  // spin in place at w = 0.2 / 0.4 = 0.5 rad/s
  sim.read(2000 * kMs, st);
  EXPECT_NEAR(st.pose.theta, 0.5, 1e-12);
  EXPECT_NEAR(st.pose.z, 0.1, 1e-12);
}

TEST(DriverCore, WatchdogZeroesSpeedsAfterCommandTimeout) {
  bd::DriverConfig c;  // command_timeout 0.3 s
  bd::SimBaseTilt sim(c.wheel_base, {});
  bd::DriverCore core(c, sim);
  bd::HardwareState st;
  EXPECT_EQ(core.update(0, st), bd::DriverStatus::Idle);
  core.command(0, {0.2, 0.2, 0.1});
  EXPECT_EQ(core.update(299 * kMs, st), bd::DriverStatus::Ok);
  EXPECT_DOUBLE_EQ(st.measured.v_left, 0.2);
  const double z_at_stop = 0.2 * 0.301;
  EXPECT_EQ(core.update(301 * kMs, st), bd::DriverStatus::WatchdogStop);
  EXPECT_EQ(st.measured.v_left, 0.0);
  EXPECT_EQ(st.measured.w_t, 0.0);
  // Stopped means stopped: the pose no longer changes.
  core.update(2000 * kMs, st);
  EXPECT_NEAR(st.pose.z, z_at_stop, 1e-12);
  // A fresh command resumes.
  core.command(2000 * kMs, {0.1, 0.1, 0.0});
  EXPECT_EQ(core.update(2100 * kMs, st), bd::DriverStatus::Ok);
  EXPECT_GT(st.pose.z, z_at_stop);
}

TEST(DriverCore, CommandsBeyondTheDeviceLimitsAreClampedAndSaidSo) {
  bd::DriverConfig c;  // 0.5 m/s per wheel, 2 rad/s tilt
  bd::SimBaseTilt sim(c.wheel_base, {});
  bd::DriverCore core(c, sim);
  bd::HardwareState st;
  EXPECT_TRUE(core.command(0, {0.9, -0.7, 3.0}));
  core.update(kMs, st);
  EXPECT_DOUBLE_EQ(st.measured.v_left, 0.5);
  EXPECT_DOUBLE_EQ(st.measured.v_right, -0.5);
  EXPECT_DOUBLE_EQ(st.measured.w_t, 2.0);
  EXPECT_FALSE(core.command(2 * kMs, {0.1, 0.1, 0.1}));
  EXPECT_TRUE(core.command(3 * kMs, {std::nan(""), 0.1, 0.1}));  // not a command: stop
  core.update(4 * kMs, st);
  EXPECT_EQ(st.measured.v_left, 0.0);
  EXPECT_EQ(st.measured.v_right, 0.0);
}

TEST(DriverCore, ShutdownLeavesTheHardwareStopped) {
  bd::DriverConfig c;
  bd::SimBaseTilt sim(c.wheel_base, {});
  bd::DriverCore core(c, sim);
  bd::HardwareState st;
  core.command(0, {0.3, 0.3, 0.3});
  core.shutdown(100 * kMs);
  sim.read(5000 * kMs, st);
  EXPECT_EQ(st.measured.v_left, 0.0);
  EXPECT_EQ(st.measured.v_right, 0.0);
  EXPECT_EQ(st.measured.w_t, 0.0);
  EXPECT_NEAR(st.pose.z, 0.03, 1e-12);
}

}  // namespace

// The driver core: the sim backend integrates (1), and the watchdog stops the robot when commands
// stop arriving, as a Create 2 (which keeps its last command forever) would not.
#include <gtest/gtest.h>

#include <cmath>

#include "facetrack/base_tilt_driver/driver.h"

namespace bd = facetrack::base_tilt_driver;

namespace {

constexpr std::int64_t kMs = 1000000;

// The sim base and sim tilt behind the driver core, as the deployment builds them.
struct SimRobot {
  bd::SimBase base{0.40, {}};
  bd::SimTilt tilt{0.0};
};

TEST(SimBackends, IntegrateWheelSpeedsIntoPoseAndTilt) {
  SimRobot sim;
  bd::BaseReading r;
  double phi = 0.0, w_t = 0.0;
  sim.base.read(0, r);
  sim.tilt.read(0, phi, w_t);
  sim.base.write(0, 0.1, 0.1);
  sim.tilt.write(0, 0.05, phi);
  sim.base.read(1000 * kMs, r);
  sim.tilt.read(1000 * kMs, phi, w_t);
  EXPECT_NEAR(r.pose.z, 0.1, 1e-12);
  EXPECT_NEAR(r.pose.x, 0.0, 1e-12);
  EXPECT_NEAR(phi, 0.05, 1e-12);
  EXPECT_EQ(w_t, 0.05);
  sim.base.write(1000 * kMs, -0.1, 0.1);  // spin in place at w = 0.2 / 0.4 = 0.5 rad/s
  sim.base.read(2000 * kMs, r);
  EXPECT_NEAR(r.pose.theta, 0.5, 1e-12);
  EXPECT_NEAR(r.pose.z, 0.1, 1e-12);
}

TEST(DriverCore, WatchdogZeroesSpeedsAfterCommandTimeout) {
  bd::DriverConfig c;  // command_timeout 0.3 s
  SimRobot sim;
  bd::DriverCore core(c, sim.base, sim.tilt);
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
  SimRobot sim;
  bd::DriverCore core(c, sim.base, sim.tilt);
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
  SimRobot sim;
  bd::DriverCore core(c, sim.base, sim.tilt);
  bd::HardwareState st;
  core.command(0, {0.3, 0.3, 0.3});
  core.shutdown(100 * kMs);
  bd::BaseReading r;
  double phi = 0.0, w_t = 0.0;
  sim.base.read(5000 * kMs, r);
  sim.tilt.read(5000 * kMs, phi, w_t);
  EXPECT_EQ(r.v_left, 0.0);
  EXPECT_EQ(r.v_right, 0.0);
  EXPECT_EQ(w_t, 0.0);
  EXPECT_NEAR(r.pose.z, 0.03, 1e-12);
}

}  // namespace

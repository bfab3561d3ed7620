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
  EXPECT_EQ(core.command(0, {0.9, -0.7, 3.0}), bd::CommandOutcome::Clamped);
  core.update(kMs, st);
  EXPECT_DOUBLE_EQ(st.measured.v_left, 0.5);
  EXPECT_DOUBLE_EQ(st.measured.v_right, -0.5);
  EXPECT_DOUBLE_EQ(st.measured.w_t, 2.0);
  EXPECT_EQ(core.command(2 * kMs, {0.1, 0.1, 0.1}), bd::CommandOutcome::Applied);
  EXPECT_EQ(core.command(3 * kMs, {std::nan(""), 0.1, 0.1}), bd::CommandOutcome::Rejected);  // not a command: stop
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

// Whatever the command, the tilt stops at its range: a command toward the stop is held at zero
// there, and one in force when the stop is reached is stopped on the next read.
TEST(DriverCore, TheTiltNeverDrivesPastItsRange) {
  bd::DriverConfig c;
  c.context.tilt_min = -0.2;
  c.context.tilt_max = 0.3;
  SimRobot sim;
  bd::DriverCore core(c, sim.base, sim.tilt);
  bd::HardwareState st;
  core.update(0, st);
  EXPECT_EQ(core.command(0, {0.0, 0.0, 1.0}), bd::CommandOutcome::Applied);
  double highest = 0.0;
  for (std::int64_t t = 1; t <= 2000; ++t) {
    core.update(t * kMs, st);
    highest = std::max(highest, st.pose.phi);
  }
  EXPECT_LE(highest, 0.3 + 1.0 * 0.001 + 1e-12) << "one read period past the stop at most";
  EXPECT_EQ(st.measured.w_t, 0.0);
  EXPECT_EQ(core.command(2001 * kMs, {0.0, 0.0, 0.5}), bd::CommandOutcome::Clamped) << "further into the stop";
  EXPECT_EQ(core.command(2002 * kMs, {0.0, 0.0, -0.5}), bd::CommandOutcome::Applied) << "away from it is fine";
  for (std::int64_t t = 2003; t <= 4000; ++t) core.update(t * kMs, st);
  EXPECT_GE(st.pose.phi, -0.2 - 0.5 * 0.001 - 1e-12);
}

}  // namespace

// The driver core: the sim backend integrates (1), and the watchdog stops the robot when commands
// stop arriving, as a Create 2 (which keeps its last command forever) would not.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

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

TEST(DriverCore, RefusesCommandsBeyondTheLimitsOrNotFiniteAndStops) {
  bd::DriverConfig c;  // 0.5 m/s per wheel, 2 rad/s tilt
  SimRobot sim;
  bd::DriverCore core(c, sim.base, sim.tilt);
  bd::HardwareState st;
  EXPECT_EQ(core.command(0, {0.1, 0.1, 0.1}), bd::CommandOutcome::Applied);
  struct Bad {
    bd::WheelSpeeds speeds;
    bd::CommandOutcome outcome;
  };
  const double inf = std::numeric_limits<double>::infinity();
  std::int64_t t = 0;
  for (const Bad& bad :
       {Bad{{0.9, -0.7, 3.0}, bd::CommandOutcome::Beyond}, Bad{{1e300, 0.1, 0.1}, bd::CommandOutcome::Beyond},
        Bad{{0.1, 0.1, -2.5}, bd::CommandOutcome::Beyond}, Bad{{std::nan(""), 0.1, 0.1}, bd::CommandOutcome::Rejected},
        Bad{{0.1, inf, 0.1}, bd::CommandOutcome::Rejected}, Bad{{0.1, 0.1, -inf}, bd::CommandOutcome::Rejected}}) {
    core.command(t += 100 * kMs, {0.1, 0.1, 0.1});
    EXPECT_EQ(core.command(t += kMs, bad.speeds), bad.outcome);
    EXPECT_TRUE(bd::refused(bad.outcome));
    core.update(t += kMs, st);
    EXPECT_EQ(st.measured.v_left, 0.0) << "refused: the robot is stopped";
    EXPECT_EQ(st.measured.v_right, 0.0);
    EXPECT_EQ(st.measured.w_t, 0.0);
  }
  // Exactly at the limits is a command, reached at the acceleration limit (4 m/s² per wheel).
  EXPECT_EQ(core.command(t += 100 * kMs, {0.5, -0.5, 2.0}), bd::CommandOutcome::Limited);
  core.update(t, st);
  EXPECT_NEAR(st.measured.v_left, 0.4, 1e-12);
  EXPECT_EQ(core.command(t += 100 * kMs, {0.5, -0.5, 2.0}), bd::CommandOutcome::Applied);
  core.update(t, st);
  EXPECT_DOUBLE_EQ(st.measured.v_left, 0.5);
  EXPECT_DOUBLE_EQ(st.measured.w_t, 2.0);
}

// Random commands within the limits at random intervals (seeded): a wheel or the tilt never
// speeds up by more than its accel limit times the time since the last write, never overshoots
// what was asked, and slows down (or stops) at once.
class Acceleration : public ::testing::TestWithParam<unsigned> {};

TEST_P(Acceleration, SpeedingUpIsLimitedAndSlowingDownIsNot) {
  std::mt19937 rng(GetParam());
  std::uniform_real_distribution<double> wheel(-0.5, 0.5), tilt(-2.0, 2.0), zero(0.0, 1.0);
  std::uniform_int_distribution<int> gap_ms(1, 60);
  bd::DriverConfig c;
  c.context.tilt_min = -100.0;  // the range is another test's
  c.context.tilt_max = 100.0;
  SimRobot sim;
  bd::DriverCore core(c, sim.base, sim.tilt);
  bd::HardwareState st;
  bd::WheelSpeeds before;
  std::int64_t t = 0, last = -1;
  int limited = 0;
  for (int i = 0; i < 2000; ++i) {
    t += gap_ms(rng) * kMs;
    bd::WheelSpeeds ask{wheel(rng), wheel(rng), tilt(rng)};
    if (zero(rng) < 0.1) ask = {};
    const auto outcome = core.command(t, ask);
    ASSERT_FALSE(bd::refused(outcome));
    limited += outcome == bd::CommandOutcome::Limited;
    core.update(t, st);
    const double dt = last < 0 ? 0.1 : std::min(0.1, static_cast<double>(t - last) * 1e-9);
    const std::pair<double, double> pairs[] = {
        {before.v_left, st.measured.v_left}, {before.v_right, st.measured.v_right}, {before.w_t, st.measured.w_t}};
    const double asked[] = {ask.v_left, ask.v_right, ask.w_t};
    const double accel[] = {c.max_wheel_accel, c.max_wheel_accel, c.max_tilt_accel};
    for (int j = 0; j < 3; ++j) {
      const auto [was, now] = pairs[j];
      const double from = (was >= 0.0) == (now >= 0.0) ? std::abs(was) : 0.0;
      ASSERT_LE(std::abs(now), std::max(from, 0.0) + accel[j] * dt + 1e-12) << "step " << i << " channel " << j;
      ASSERT_LE(std::abs(now), std::abs(asked[j]) + 1e-12) << "never beyond what was asked";
      ASSERT_TRUE(now == 0.0 || (now > 0.0) == (asked[j] > 0.0)) << "never the wrong way";
      if (std::abs(asked[j]) <= from && (asked[j] >= 0.0) == (was >= 0.0)) {
        ASSERT_EQ(now, asked[j]) << "slowing is free";
      }
    }
    before = st.measured;
    last = t;
  }
  EXPECT_GT(limited, 100) << "the sweep exercises the limit";
}

INSTANTIATE_TEST_SUITE_P(Seeds, Acceleration, ::testing::Values(1u, 2u, 3u));

TEST(DriverCore, ShutdownLeavesTheHardwareStopped) {
  bd::DriverConfig c;
  SimRobot sim;
  bd::DriverCore core(c, sim.base, sim.tilt);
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

// Whatever the command, the tilt stops at its range: braked on the way so that it never passes
// it, and a command toward the stop is refused for the tilt there.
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
    if (t % 10 == 0) core.command(t * kMs, {0.0, 0.0, 1.0});  // insisting, toward the stop
    core.update(t * kMs, st);
    highest = std::max(highest, st.pose.phi);
  }
  EXPECT_LE(highest, 0.3 + 1e-12) << "braked into the stop: never past it";
  EXPECT_GT(st.pose.phi, 0.3 - 1e-4) << "at the stop";
  EXPECT_EQ(st.measured.w_t, 0.0);
  EXPECT_EQ(core.command(2001 * kMs, {0.0, 0.0, 0.5}), bd::CommandOutcome::TiltAtStop) << "further into the stop";
  EXPECT_FALSE(bd::refused(core.command(2002 * kMs, {0.0, 0.0, -0.5}))) << "away from it is fine";
  for (std::int64_t t = 2003; t <= 4000; ++t) core.update(t * kMs, st);
  EXPECT_GE(st.pose.phi, -0.2 - 0.5 * 0.001 - 1e-12);
}

}  // namespace

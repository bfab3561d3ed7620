// The controller core: law (11)/(22) gives the exponential decay of (7); saturation keeps
// centring ahead of approach; the PID fallback takes over near the singular surface (9) with
// hysteresis; a lost face is coasted, searched for, then given up; and no command is ever
// non-finite, outside the limits, or changed faster than the acceleration limit.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "facetrack/tracking_controller/controller.h"

namespace tc = facetrack::tracking_controller;
namespace fm = facetrack::model;

namespace {

constexpr std::int64_t kPeriodNs = 33333333;

tc::TrackingControllerConfig table1() { return {}; }

// No acceleration limit: the law's own command comes out on the first step.
tc::TrackingControllerConfig unrated() {
  tc::TrackingControllerConfig c;
  c.limits.accel = Eigen::Vector3d::Constant(1e9);
  return c;
}

tc::ControllerInput seen(double xi, double yi, double dx, double phi = 0.0, std::int64_t stamp = 0) {
  tc::ControllerInput in;
  in.stamp_ns = stamp;
  in.detected = true;
  in.x_i << xi, yi, dx;
  in.pose.phi = phi;
  return in;
}

tc::ControllerInput unseen(std::int64_t stamp) {
  tc::ControllerInput in;
  in.stamp_ns = stamp;
  return in;
}

// Received `age_s` after its capture (negative: stamped in the future), at 1000 s on the clock.
tc::ControllerInput received(double age_s) {
  tc::ControllerInput in = seen(20, 10, 40, 0.0, 1000'000'000'000);
  in.received_ns = in.stamp_ns + static_cast<std::int64_t>(age_s * 1e9);
  return in;
}

void expect_inside_limits(const Eigen::Vector3d& u, const tc::Limits& l) {
  ASSERT_TRUE(u.allFinite());
  EXPECT_LE(std::abs(u.x()), l.v_max + 1e-12);
  EXPECT_LE(std::abs(u.y()), l.w_max + 1e-12);
  EXPECT_LE(std::abs(u.z()), l.w_t_max + 1e-12);
  EXPECT_LE(std::abs(u.x() - l.wheel_base * u.y() / 2), l.wheel_speed_max + 1e-12);
  EXPECT_LE(std::abs(u.x() + l.wheel_base * u.y() / 2), l.wheel_speed_max + 1e-12);
}

TEST(TrackingController, DefaultsAreTableI) {
  const tc::TrackingControllerConfig c = table1();
  EXPECT_EQ(c.model.intrinsics.fx, 294.0);
  EXPECT_EQ(c.model.intrinsics.fy, 312.0);
  EXPECT_EQ(c.model.intrinsics.face_width, 0.15);
  EXPECT_EQ(c.desired, Eigen::Vector3d(0, 0, 40));
  EXPECT_TRUE(c.rho.cwiseProduct(c.beta).isApprox(Eigen::Vector3d(0.4, 1.5, 0.2)));
}

// Law (11) makes the model's error rate exactly -diag(ρβ) X_e, (7), when nothing saturates.
TEST(TrackingController, LawGivesTheDecayOfEquation7) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  tc::TrackingControllerConfig c = unrated();
  c.limits = {100.0, 100.0, 100.0, 100.0, 0.4, -1.5, 1.5, Eigen::Vector3d::Constant(1e9)};
  c.velocity_source = tc::VelocitySource::Truth;
  for (int n = 0; n < 1000; ++n) {
    tc::TrackingController ctl(c);
    tc::ControllerInput in = seen(60 * u(rng), 50 * u(rng), 40 + 15 * u(rng), 0.4 * u(rng));
    in.pose.theta = M_PI * u(rng);
    in.v_head << 0.2 * u(rng), 0.05 * u(rng), 0.2 * u(rng);
    const tc::ControllerOutput out = ctl.step(in);
    ASSERT_EQ(out.mode, tc::Mode::Tracking);
    const fm::ImageModel m = fm::image_model(in.x_i, in.pose.phi, in.pose.theta, in.v_head, c.model);
    const Eigen::Vector3d x_e_dot = -(m.a_diag.cwiseProduct(in.x_i) + m.b * out.u + m.c);
    const Eigen::Vector3d expected = -c.rho.cwiseProduct(c.beta).cwiseProduct(out.x_e);
    ASSERT_LT((x_e_dot - expected).norm(), 1e-9 * std::max(1.0, expected.norm())) << n;
  }
}

TEST(TrackingController, AtTheDesiredStateTheCommandIsZero) {
  tc::TrackingController ctl(unrated());
  const tc::ControllerOutput out = ctl.step(seen(0, 0, 40));
  EXPECT_EQ(out.mode, tc::Mode::Tracking);
  EXPECT_LT(out.u.norm(), 1e-12);
}

TEST(TrackingController, SignsMoveTowardTheFace) {
  auto first = [](const tc::ControllerInput& in) { return tc::TrackingController(unrated()).step(in).u; };
  EXPECT_GT(first(seen(0, 0, 30)).x(), 0.0);   // small face (far): drive forward
  EXPECT_LT(first(seen(0, 0, 50)).x(), 0.0);   // big face (too close): back off
  EXPECT_LT(first(seen(30, 0, 40)).y(), 0.0);  // face right of centre: turn right (w < 0)
  EXPECT_GT(first(seen(0, 30, 40)).z(), 0.0);  // face above centre: tilt up
}

// Saturated, the command keeps the centring rates the law asks for and gives up approach first.
TEST(TrackingController, SaturationFavoursCentringOverApproach) {
  tc::TrackingControllerConfig c = unrated();
  c.limits.v_max = 0.05;  // far too slow for the approach below
  tc::TrackingController ctl(c);
  const tc::ControllerInput in = seen(-30, 20, 20);  // far away and off-centre
  const tc::ControllerOutput out = ctl.step(in);
  ASSERT_EQ(out.mode, tc::Mode::Tracking);
  expect_inside_limits(out.u, c.limits);
  EXPECT_NEAR(std::abs(out.u.x()), 0.05, 1e-12);   // approach saturated
  const Eigen::Vector3d rates = -(out.b * out.u);  // X_e rates with V_h = 0
  const Eigen::Vector3d wanted = -c.rho.cwiseProduct(c.beta).cwiseProduct(out.x_e);
  EXPECT_NEAR(rates.x(), wanted.x(), 1e-9);  // centring untouched
  EXPECT_NEAR(rates.y(), wanted.y(), 1e-9);
  EXPECT_LT(std::abs(rates.z()), std::abs(wanted.z()));  // approach slowed
  EXPECT_GT(rates.z() * wanted.z(), 0.0);                // but still the right way
}

TEST(TrackingController, TiltStopsAtItsLimit) {
  tc::TrackingController ctl(unrated());
  const tc::Limits l = table1().limits;
  const tc::ControllerOutput out = ctl.step(seen(0, 60, 40, l.tilt_max));  // face above, tilt at max
  EXPECT_LE(out.u.z(), 1e-12);
}

// Tilting up toward the stop, the rate brakes in time: it reaches zero at the limit, never
// passes it, and never falls by more than accel · dt in one step.
TEST(TrackingController, TiltBrakesIntoItsLimitWithoutAJump) {
  const tc::TrackingControllerConfig c = table1();
  tc::TrackingController ctl(c);
  double phi = c.limits.tilt_max - 0.3, prev = 0.0;
  const double dt = kPeriodNs * 1e-9;
  std::int64_t t = 0;
  for (int k = 0; k < 120; ++k) {
    const tc::ControllerOutput out = ctl.step(seen(0, 80, 40, phi, t += kPeriodNs));  // face far above
    ASSERT_LE(std::abs(out.u.z() - prev), c.limits.accel.z() * dt + 1e-9) << k;
    prev = out.u.z();
    phi += out.u.z() * dt;
    ASSERT_LE(phi, c.limits.tilt_max + 1e-9) << k;
  }
  EXPECT_NEAR(phi, c.limits.tilt_max, 1e-3);
  EXPECT_NEAR(prev, 0.0, c.limits.accel.z() * dt);
}

struct BadInput {
  const char* name;
  tc::ControllerInput in;
  tc::Mode mode;
};
// Names the case in gtest's messages (ctest names carry no values: NO_PRETTY_VALUES).
void PrintTo(const BadInput& c, std::ostream* os) { *os << c.name; }

class ControllerBadInput : public ::testing::TestWithParam<BadInput> {};

TEST_P(ControllerBadInput, IsRefusedWithZeroCommandAndAReason) {
  tc::TrackingController ctl(table1());
  const tc::ControllerOutput out = ctl.step(GetParam().in);
  EXPECT_EQ(out.mode, GetParam().mode);
  EXPECT_EQ(out.u, Eigen::Vector3d::Zero());
  EXPECT_TRUE(out.x_e.allFinite());
  EXPECT_TRUE(out.b.allFinite());
}

const double kNaN = std::nan("");
const double kInf = INFINITY;

INSTANTIATE_TEST_SUITE_P(Cases, ControllerBadInput,
                         ::testing::Values(BadInput{"nan_x", seen(kNaN, 0, 40), tc::Mode::InvalidInput},
                                           BadInput{"inf_y", seen(0, kInf, 40), tc::Mode::InvalidInput},
                                           BadInput{"nan_width", seen(0, 0, kNaN), tc::Mode::InvalidInput},
                                           BadInput{"zero_width", seen(0, 0, 0), tc::Mode::InvalidInput},
                                           BadInput{"negative_width", seen(0, 0, -5), tc::Mode::InvalidInput},
                                           BadInput{"nan_tilt", seen(0, 0, 40, kNaN), tc::Mode::InvalidInput},
                                           BadInput{"huge_width", seen(0, 0, 1e6), tc::Mode::InvalidInput},
                                           BadInput{"too_far", seen(0, 0, 1.0), tc::Mode::InvalidInput},
                                           BadInput{"right_of_the_image", seen(400, 0, 40), tc::Mode::InvalidInput},
                                           BadInput{"below_the_image", seen(0, -300, 40), tc::Mode::InvalidInput},
                                           BadInput{"stamped_10_s_in_the_future", received(-10.0),
                                                    tc::Mode::InvalidInput},
                                           BadInput{"stamped_0_2_s_ahead", received(-0.2), tc::Mode::InvalidInput},
                                           BadInput{"captured_a_second_ago", received(1.0), tc::Mode::InvalidInput},
                                           BadInput{"no_face", tc::ControllerInput{}, tc::Mode::NoFace}),
                         [](const auto& case_info) { return std::string(case_info.param.name); });

// The plausibility bounds refuse only what no face gives: a face whose centre is just past the
// image edge (half of it still in view) is tracked.
TEST(ControllerBadInput, AFaceHalfInViewIsTracked) {
  tc::TrackingController ctl(table1());
  EXPECT_EQ(ctl.step(seen(170, 0, 40)).mode, tc::Mode::Tracking);
  EXPECT_EQ(ctl.step(seen(0, 125, 40, 0.0, 33333333)).mode, tc::Mode::Tracking);
}

// Bad measurements in the middle of tracking: the mode says so at once, and the command goes to
// exactly zero at the acceleration limit (a stop that jumps would break the bumpless rule).
TEST(TrackingController, InvalidInputAfterTrackingRampsToExactlyZero) {
  const tc::TrackingControllerConfig c = table1();
  tc::TrackingController ctl(c);
  std::int64_t t = 0;
  tc::ControllerOutput out;
  for (int k = 0; k < 60; ++k) out = ctl.step(seen(-30, 20, 30, 0.0, t += kPeriodNs));
  ASSERT_GT(out.u.norm(), 0.01);
  const double dt = kPeriodNs * 1e-9;
  const int frames = static_cast<int>(std::ceil((out.u.cwiseAbs().cwiseQuotient(c.limits.accel * dt)).maxCoeff()));
  Eigen::Vector3d prev = out.u;
  for (int k = 0; k <= frames; ++k) {
    out = ctl.step(seen(std::nan(""), 0, 40, 0.0, t += kPeriodNs));
    ASSERT_EQ(out.mode, tc::Mode::InvalidInput);
    for (int j = 0; j < 3; ++j) ASSERT_LE(std::abs(out.u[j] - prev[j]), c.limits.accel[j] * dt + 1e-9);
    prev = out.u;
  }
  EXPECT_EQ(out.u, Eigen::Vector3d::Zero()) << "after " << frames << " frames";
}

// Sweep states from on the singular surface (9) to well off it: every command finite and inside
// the limits; below the threshold, the PID fallback, which needs no B_i⁻¹.
class NearSingularSurface : public ::testing::TestWithParam<std::uint64_t> {};

TEST_P(NearSingularSurface, CommandsStayFiniteAndInsideTheLimits) {
  std::mt19937_64 rng(GetParam());
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const tc::TrackingControllerConfig c = unrated();
  const fm::ImageModelParams& p = c.model;
  const double s = p.intrinsics.fy * p.camera_offset / (p.intrinsics.fx * p.intrinsics.face_width);
  int fallback = 0, tracking = 0;
  for (int n = 0; n < 20000; ++n) {
    tc::TrackingController ctl(c);
    // Faces 5 to 75 px wide: narrower ones are farther than 30 m, and dropped as implausible.
    tc::ControllerInput in = seen(160 * u(rng), 120 * u(rng), 40 + 35 * u(rng));
    const double h = in.x_i.y() + s * in.x_i.z();
    in.pose.phi = std::atan(p.intrinsics.fy / h) + 0.05 * u(rng) * std::pow(10.0, -4.0 * std::abs(u(rng)));
    const tc::ControllerOutput out = ctl.step(in);
    expect_inside_limits(out.u, c.limits);
    const double si = fm::singularity_index(in.x_i, in.pose.phi, p);
    if (si < c.si_threshold) {
      ASSERT_EQ(out.mode, tc::Mode::PidFallback) << "SI " << si;
      ++fallback;
    } else if (out.mode == tc::Mode::Tracking) {
      ++tracking;
    }
  }
  EXPECT_GT(fallback, 1000);  // the sweep covers both sides of the threshold
  EXPECT_GT(tracking, 1000);
}

INSTANTIATE_TEST_SUITE_P(Seeds, NearSingularSurface, ::testing::Values(21u, 22u));

// SI falls through the threshold and rises back: PID_FALLBACK below it, TRACKING only above
// threshold + hysteresis, and no step changes a command by more than accel · dt.
TEST(TrackingController, FallbackSwitchesWithHysteresisAndWithoutJumps) {
  const tc::TrackingControllerConfig c = table1();
  tc::TrackingController ctl(c);
  const fm::ImageModelParams& p = c.model;
  const double s = p.intrinsics.fy * p.camera_offset / (p.intrinsics.fx * p.intrinsics.face_width);
  const Eigen::Vector3d x_i(10.0, 5.0, 35.0);
  const double h = x_i.y() + s * x_i.z();
  // φ at which SI equals a given value: SI = f_y - h tan φ.
  auto phi_for = [&](double si) { return std::atan((p.intrinsics.fy - si) / h); };
  const double thr = c.si_threshold, hys = c.si_hysteresis;
  const double profile[] = {thr + 100, thr + 10, thr - 10, thr - 5, thr + 5, thr + hys - 1, thr + hys + 5, thr + 100};
  const tc::Mode expected[] = {tc::Mode::Tracking,    tc::Mode::Tracking,    tc::Mode::PidFallback,
                               tc::Mode::PidFallback, tc::Mode::PidFallback, tc::Mode::PidFallback,
                               tc::Mode::Tracking,    tc::Mode::Tracking};
  Eigen::Vector3d prev = Eigen::Vector3d::Zero();
  std::int64_t t = 0;
  for (int k = 0; k < 8; ++k) {
    for (int rep = 0; rep < 30; ++rep) {
      const tc::ControllerOutput out = ctl.step(seen(x_i.x(), x_i.y(), x_i.z(), phi_for(profile[k]), t += kPeriodNs));
      ASSERT_EQ(out.mode, expected[k]) << "segment " << k;
      const Eigen::Vector3d step = (out.u - prev).cwiseAbs();
      for (int j = 0; j < 3; ++j) ASSERT_LE(step[j], c.limits.accel[j] * kPeriodNs * 1e-9 + 1e-9) << k;
      expect_inside_limits(out.u, c.limits);
      prev = out.u;
    }
  }
}

// Lost face: HOLD while the gap is short, then SEARCH toward the side it was last seen, then
// STOPPED with zero speeds; a face coming back is tracked again without a jump.
TEST(TrackingController, LostFaceIsCoastedSearchedThenGivenUp) {
  const tc::TrackingControllerConfig c = table1();
  tc::TrackingController ctl(c);
  std::int64_t t = 0, prev_t = 0;
  Eigen::Vector3d prev = Eigen::Vector3d::Zero();
  // At most accel · dt, with dt the real time since the previous step.
  auto check_step = [&](const tc::ControllerOutput& out) {
    const double dt = static_cast<double>(t - prev_t) * 1e-9;
    for (int j = 0; j < 3; ++j) ASSERT_LE(std::abs(out.u[j] - prev[j]), c.limits.accel[j] * dt + 1e-9);
    prev = out.u;
    prev_t = t;
  };
  prev_t = -kPeriodNs;  // the first step uses the nominal period
  for (int k = 0; k < 30; ++k) {
    const tc::ControllerOutput out = ctl.step(seen(25, 0, 40, 0.0, t));  // right of centre
    check_step(out);
    t += kPeriodNs;
  }
  t -= kPeriodNs;
  const int hold_frames = static_cast<int>(c.lost.hold_time * 30);
  const int search_frames = static_cast<int>(c.lost.search_time * 30);
  for (int k = 0; k < hold_frames - 1; ++k) {
    const tc::ControllerOutput out = ctl.step(unseen(t += kPeriodNs));
    ASSERT_EQ(out.mode, tc::Mode::Hold) << k;
    check_step(out);
  }
  t += 2 * kPeriodNs;
  tc::ControllerOutput out;
  for (int k = 0; k < search_frames - 3; ++k) {
    out = ctl.step(unseen(t += kPeriodNs));
    ASSERT_EQ(out.mode, tc::Mode::Search) << k;
    check_step(out);
  }
  EXPECT_LT(out.u.y(), 0.0) << "the face was last seen on the right: turn right";
  EXPECT_EQ(out.u.x(), 0.0);
  t += 3 * kPeriodNs;
  for (int k = 0; k < 60; ++k) {
    out = ctl.step(unseen(t += kPeriodNs));
    ASSERT_EQ(out.mode, tc::Mode::Stopped);
    check_step(out);
  }
  EXPECT_EQ(out.u, Eigen::Vector3d::Zero());
  out = ctl.step(seen(5, 0, 40, 0.0, t += kPeriodNs));
  EXPECT_EQ(out.mode, tc::Mode::Tracking);
  check_step(out);
}

// A stamp within the allowed age and lead (clock skew) is tracked.
TEST(ControllerBadInput, AFreshStampIsTracked) {
  for (double age : {0.0, 0.3, -0.05}) {
    tc::TrackingController ctl(table1());
    EXPECT_EQ(ctl.step(received(age)).mode, tc::Mode::Tracking) << age;
  }
}

// SEARCH turns toward where the face is expected, not toward the sign of a near-zero position:
// a face lost near the centre (an occlusion) is waited for; one lost near the centre while moving
// right is searched for on the right.
struct LostAt {
  const char* name;
  double x0, vx;  // px, px/s: the face's image position and velocity before it is lost
  int turn;       // the sign of the SEARCH turn w (0: none)
};
void PrintTo(const LostAt& c, std::ostream* os) { *os << c.name; }
class SearchDirection : public ::testing::TestWithParam<LostAt> {};

TEST_P(SearchDirection, ComesFromTheLastMeasurementAndItsVelocity) {
  const tc::TrackingControllerConfig c = table1();
  tc::TrackingController ctl(c);
  std::int64_t t = 0;
  for (int k = 0; k < 10; ++k) {
    ctl.step(seen(GetParam().x0 + GetParam().vx * (k - 9) / 30.0, 0, 40, 0.0, t));
    t += kPeriodNs;
  }
  tc::ControllerOutput out;
  for (int k = 0; k < static_cast<int>((c.lost.hold_time + 2.0) * 30); ++k) out = ctl.step(unseen(t += kPeriodNs));
  ASSERT_EQ(out.mode, tc::Mode::Search);
  EXPECT_EQ((out.u.y() > 0.0) - (out.u.y() < 0.0), GetParam().turn) << "w = " << out.u.y();
}

INSTANTIATE_TEST_SUITE_P(Cases, SearchDirection,
                         ::testing::Values(LostAt{"centred_and_still", -0.24, 0.0, 0},
                                           LostAt{"centred_moving_right", 2.0, 60.0, -1},
                                           LostAt{"centred_moving_left", -2.0, -60.0, 1},
                                           LostAt{"right_and_still", 40.0, 0.0, -1},
                                           LostAt{"right_coming_back_left", 40.0, -60.0, 1}),
                         [](const auto& case_info) { return std::string(case_info.param.name); });

// The head-velocity estimator on a head walking at constant velocity past a robot that moves.
TEST(HeadVelocityEstimator, ConvergesToTheTrueVelocity) {
  const fm::Intrinsics k;
  const fm::RobotGeometry g;
  tc::HeadVelocityEstimator est({}, k, g);
  const Eigen::Vector3d v_true(0.08, 0.0, -0.05);
  Eigen::Vector3d head(0.2, 1.6, 1.8);
  fm::RobotPose pose;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 0.5);
  double first_std = 0.0;
  for (int n = 0; n <= 300; ++n) {  // 10 s at 30 Hz
    const double t = n / 30.0;
    Eigen::Vector3d x_i = fm::image_state(fm::camera_point(head, pose, g), k);
    x_i += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    est.update(t, x_i, pose);
    if (n == 2) first_std = est.velocity_std().norm();
    head += v_true / 30.0;
    pose = fm::integrate(pose, 0.05, 0.1, 0.02, 1.0 / 30.0);
  }
  const Eigen::Vector3d err = est.velocity() - v_true, std = est.velocity_std();
  EXPECT_LT(err.norm(), 0.03) << est.velocity().transpose() << " std " << std.transpose();
  for (int j = 0; j < 3; ++j)
    EXPECT_LT(std::abs(err[j]), 3 * std[j]) << "axis " << j << ": the 1σ it reports is honest";
  EXPECT_LT(est.velocity_std().norm(), first_std);
  EXPECT_TRUE(est.velocity_std().allFinite());
}

}  // namespace

// Stamps come from the wire: a stranger's can be any two int64, and the step between them must
// neither overflow (UBSan in scripts/test --sanitizers; fuzz_face_observation found it) nor give a
// command outside the limits.
TEST(ControllerStamps, AnyTwoStampsNeitherOverflowNorLeaveTheLimits) {
  const std::int64_t extremes[] = {std::numeric_limits<std::int64_t>::max(), std::numeric_limits<std::int64_t>::min(),
                                   0, -1, std::numeric_limits<std::int64_t>::max() - 5};
  tc::TrackingController ctl(table1());
  const auto limits = table1().limits;
  for (const std::int64_t a : extremes)
    for (const std::int64_t b : extremes) {
      ctl.step(seen(30.0, -20.0, 38.0, 0.1, a));
      const tc::ControllerOutput out = ctl.step(seen(30.0, -20.0, 38.0, 0.1, b));
      ASSERT_TRUE(out.u.allFinite()) << a << " then " << b;
      EXPECT_LE(std::abs(out.u.x()), limits.v_max);
      EXPECT_LE(std::abs(out.u.y()), limits.w_max);
      EXPECT_LE(std::abs(out.u.z()), limits.w_t_max);
    }
  EXPECT_GT(tc::seconds_between(std::numeric_limits<std::int64_t>::min(), std::numeric_limits<std::int64_t>::max()),
            1.8e10);  // s: 2^64 ns, not a wrapped negative
  EXPECT_DOUBLE_EQ(tc::seconds_between(1000, 34334333), 0.034333333);
}

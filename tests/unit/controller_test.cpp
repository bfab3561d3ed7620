// The controller core: law (11)/(22) gives the exponential decay of (7), and no command ever
// leaves it non-finite or outside the limits, however close the state is to the singular
// surface (9).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "facetrack/tracking_controller/controller.h"

namespace tc = facetrack::tracking_controller;
namespace fm = facetrack::model;

namespace {

tc::TrackingControllerConfig table1() { return {}; }

tc::ControllerInput seen(double xi, double yi, double dx, double phi = 0.0) {
  tc::ControllerInput in;
  in.detected = true;
  in.x_i << xi, yi, dx;
  in.phi = phi;
  return in;
}

TEST(TrackingController, DefaultsAreTableI) {
  const tc::TrackingControllerConfig c = table1();
  EXPECT_EQ(c.model.intrinsics.fx, 294.0);
  EXPECT_EQ(c.model.intrinsics.fy, 312.0);
  EXPECT_EQ(c.model.intrinsics.face_width, 0.15);
  EXPECT_EQ(c.desired, Eigen::Vector3d(0, 0, 40));
  EXPECT_TRUE(c.rho.cwiseProduct(c.beta).isApprox(Eigen::Vector3d(0.4, 1.5, 0.2)));
}

// Law (11) makes the model's error rate exactly -diag(ρβ) X_e, (7).
TEST(TrackingController, LawGivesTheDecayOfEquation7) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  tc::TrackingControllerConfig c = table1();
  c.limits = {100.0, 100.0, 100.0};
  c.velocity_source = tc::VelocitySource::Truth;
  const tc::TrackingController ctl(c);
  for (int n = 0; n < 1000; ++n) {
    tc::ControllerInput in = seen(60 * u(rng), 50 * u(rng), 40 + 15 * u(rng), 0.4 * u(rng));
    in.theta = M_PI * u(rng);
    in.v_head << 0.2 * u(rng), 0.05 * u(rng), 0.2 * u(rng);
    const tc::ControllerOutput out = ctl.step(in);
    ASSERT_EQ(out.mode, tc::Mode::Tracking);
    const fm::ImageModel m = fm::image_model(in.x_i, in.phi, in.theta, in.v_head, c.model);
    const Eigen::Vector3d x_dot = m.a_diag.cwiseProduct(in.x_i) + m.b * out.u + m.c;
    const Eigen::Vector3d x_e_dot = -x_dot;  // X_f is fixed
    const Eigen::Vector3d expected = -c.rho.cwiseProduct(c.beta).cwiseProduct(out.x_e);
    ASSERT_LT((x_e_dot - expected).norm(), 1e-9 * std::max(1.0, expected.norm())) << n;
  }
}

TEST(TrackingController, AtTheDesiredStateTheCommandIsZero) {
  const tc::TrackingController ctl(table1());
  const tc::ControllerOutput out = ctl.step(seen(0, 0, 40));
  EXPECT_EQ(out.mode, tc::Mode::Tracking);
  EXPECT_LT(out.u.norm(), 1e-12);
}

TEST(TrackingController, SignsMoveTowardTheFace) {
  const tc::TrackingController ctl(table1());
  // A small face (far away) straight ahead: drive forward.
  EXPECT_GT(ctl.step(seen(0, 0, 30)).u.x(), 0.0);
  // A big face (too close): back off.
  EXPECT_LT(ctl.step(seen(0, 0, 50)).u.x(), 0.0);
  // Face right of centre (x_i > 0): turn right, w < 0.
  EXPECT_LT(ctl.step(seen(30, 0, 40)).u.y(), 0.0);
  // Face above centre (y_i > 0): tilt up, w_t > 0.
  EXPECT_GT(ctl.step(seen(0, 30, 40)).u.z(), 0.0);
}

struct BadInput {
  const char* name;
  tc::ControllerInput in;
  tc::Mode mode;
};

class ControllerBadInput : public ::testing::TestWithParam<BadInput> {};

TEST_P(ControllerBadInput, IsRefusedWithZeroCommandAndAReason) {
  const tc::TrackingController ctl(table1());
  const tc::ControllerOutput out = ctl.step(GetParam().in);
  EXPECT_EQ(out.mode, GetParam().mode);
  EXPECT_EQ(out.u, Eigen::Vector3d::Zero());
  EXPECT_TRUE(out.x_e.allFinite());
  EXPECT_TRUE(out.b.allFinite());
}

const double kNaN = std::nan("");
const double kInf = INFINITY;

INSTANTIATE_TEST_SUITE_P(
    Cases, ControllerBadInput,
    ::testing::Values(BadInput{"nan_x", seen(kNaN, 0, 40), tc::Mode::InvalidInput},
                      BadInput{"inf_y", seen(0, kInf, 40), tc::Mode::InvalidInput},
                      BadInput{"nan_width", seen(0, 0, kNaN), tc::Mode::InvalidInput},
                      BadInput{"zero_width", seen(0, 0, 0), tc::Mode::InvalidInput},
                      BadInput{"negative_width", seen(0, 0, -5), tc::Mode::InvalidInput},
                      BadInput{"nan_tilt", seen(0, 0, 40, kNaN), tc::Mode::InvalidInput},
                      BadInput{"no_face", tc::ControllerInput{}, tc::Mode::NoFace}),
    [](const auto& case_info) { return std::string(case_info.param.name); });

// Sweep states from on the singular surface (9) to well off it: every command finite and inside
// the limits; below the threshold, zero and SINGULAR.
class NearSingularSurface : public ::testing::TestWithParam<std::uint64_t> {};

TEST_P(NearSingularSurface, CommandsStayFiniteAndInsideTheLimits) {
  std::mt19937_64 rng(GetParam());
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  tc::TrackingControllerConfig c = table1();
  const tc::TrackingController ctl(c);
  const fm::ImageModelParams& p = c.model;
  const double s = p.intrinsics.fy * p.camera_offset / (p.intrinsics.fx * p.intrinsics.face_width);
  int singular = 0, tracking = 0;
  for (int n = 0; n < 20000; ++n) {
    tc::ControllerInput in = seen(160 * u(rng), 120 * u(rng), 40 + 39 * u(rng));
    const double h = in.x_i.y() + s * in.x_i.z();
    // φ on the surface plus a small offset, so SI runs from 0 up past the threshold.
    in.phi = std::atan(p.intrinsics.fy / h) + 0.05 * u(rng) * std::pow(10.0, -4.0 * std::abs(u(rng)));
    const tc::ControllerOutput out = ctl.step(in);
    ASSERT_TRUE(out.u.allFinite()) << n;
    ASSERT_LE(std::abs(out.u.x()), c.limits.v_max);
    ASSERT_LE(std::abs(out.u.y()), c.limits.w_max);
    ASSERT_LE(std::abs(out.u.z()), c.limits.w_t_max);
    const double si = fm::singularity_index(in.x_i, in.phi, p);
    if (si < c.si_threshold) {
      ASSERT_EQ(out.mode, tc::Mode::Singular) << "SI " << si;
      ASSERT_EQ(out.u, Eigen::Vector3d::Zero());
      ++singular;
    } else if (out.mode == tc::Mode::Tracking) {
      ++tracking;
    }
  }
  // The sweep must really cover both sides of the threshold.
  EXPECT_GT(singular, 1000);
  EXPECT_GT(tracking, 1000);
}

INSTANTIATE_TEST_SUITE_P(Seeds, NearSingularSurface, ::testing::Values(21u, 22u));

}  // namespace

// The image-plane model (3) against the geometry it comes from: the pinhole projection of the
// head through the camera pose of (1)-(2). If the analytic B_i, A_i X_i + C_i or SI disagree with
// the geometry, these tests fail.
#include <gtest/gtest.h>

#include <Eigen/LU>

#include <cmath>
#include <random>

#include "facetrack/model/geometry.h"
#include "facetrack/model/image_model.h"

namespace fm = facetrack::model;

namespace {

struct State {
  fm::RobotPose pose;
  Eigen::Vector3d head;
  Eigen::Vector3d v_head;
};

fm::Intrinsics intrinsics() { return {294.0, 312.0, 0.15}; }
fm::RobotGeometry geometry() { return {1.40, 0.05}; }
fm::ImageModelParams params() { return {intrinsics(), geometry().camera_offset}; }

Eigen::Vector3d project(const State& s) {
  return fm::image_state(fm::camera_point(s.head, s.pose, geometry()), intrinsics());
}

// A random state with the head 0.5 to 4 m in front of the camera and inside a wide field of view.
State random_state(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  State s;
  s.pose.z = 2.0 * u(rng);
  s.pose.x = 2.0 * u(rng);
  s.pose.theta = M_PI * u(rng);
  s.pose.phi = 0.7 * u(rng);
  const double range = 2.25 + 1.75 * u(rng);
  const double bearing = 0.5 * u(rng), elevation = s.pose.phi + 0.4 * u(rng);
  const double heading = s.pose.theta + bearing;
  s.head << s.pose.x + range * std::cos(elevation) * std::sin(heading),
      geometry().tilt_axis_height + range * std::sin(elevation),
      s.pose.z + range * std::cos(elevation) * std::cos(heading);
  s.v_head << 0.5 * u(rng), 0.2 * u(rng), 0.5 * u(rng);
  return s;
}

// d X_i / dt when the robot alone moves with u: central difference over ±h.
Eigen::Vector3d numeric_robot_rate(const State& s, const Eigen::Vector3d& u, double h) {
  State plus = s, minus = s;
  plus.pose = fm::integrate(s.pose, u.x(), u.y(), u.z(), h);
  minus.pose = fm::integrate(s.pose, u.x(), u.y(), u.z(), -h);
  return (project(plus) - project(minus)) / (2.0 * h);
}

// d X_i / dt when the head alone moves with V_h.
Eigen::Vector3d numeric_head_rate(const State& s, double h) {
  State plus = s, minus = s;
  plus.head += s.v_head * h;
  minus.head -= s.v_head * h;
  return (project(plus) - project(minus)) / (2.0 * h);
}

double relative_error(const Eigen::Vector3d& analytic, const Eigen::Vector3d& numeric) {
  return (analytic - numeric).norm() / std::max(numeric.norm(), 1e-12);
}

constexpr double kStep = 1e-5;  // s; truncation error O(h²) stays far below 1e-6 relative
constexpr double kTolerance = 1e-6;

class ImageModelSweep : public ::testing::TestWithParam<std::uint64_t> {};

TEST_P(ImageModelSweep, EveryColumnOfBiMatchesTheGeometry) {
  std::mt19937_64 rng(GetParam());
  for (int n = 0; n < 1000; ++n) {
    const State s = random_state(rng);
    const Eigen::Vector3d x_i = project(s);
    const fm::ImageModel m = fm::image_model(x_i, s.pose.phi, s.pose.theta, s.v_head, params());
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d numeric = numeric_robot_rate(s, Eigen::Vector3d::Unit(j), kStep);
      ASSERT_LT(relative_error(m.b.col(j), numeric), kTolerance)
          << "column " << j + 1 << " of B_i, state " << n << ": analytic " << m.b.col(j).transpose() << " numeric "
          << numeric.transpose();
    }
  }
}

TEST_P(ImageModelSweep, AiXiPlusCiMatchesAMovingHead) {
  std::mt19937_64 rng(GetParam());
  for (int n = 0; n < 1000; ++n) {
    const State s = random_state(rng);
    const Eigen::Vector3d x_i = project(s);
    const fm::ImageModel m = fm::image_model(x_i, s.pose.phi, s.pose.theta, s.v_head, params());
    const Eigen::Vector3d analytic = m.a_diag.cwiseProduct(x_i) + m.c;
    const Eigen::Vector3d numeric = numeric_head_rate(s, kStep);
    ASSERT_LT(relative_error(analytic, numeric), kTolerance)
        << "state " << n << ": analytic " << analytic.transpose() << " numeric " << numeric.transpose();
  }
}

TEST_P(ImageModelSweep, FullModelMatchesRobotAndHeadMovingTogether) {
  std::mt19937_64 rng(GetParam());
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n = 0; n < 1000; ++n) {
    const State s = random_state(rng);
    const Eigen::Vector3d cmd(0.5 * u(rng), 1.0 * u(rng), 0.5 * u(rng));
    State plus = s, minus = s;
    plus.pose = fm::integrate(s.pose, cmd.x(), cmd.y(), cmd.z(), kStep);
    minus.pose = fm::integrate(s.pose, cmd.x(), cmd.y(), cmd.z(), -kStep);
    plus.head += s.v_head * kStep;
    minus.head -= s.v_head * kStep;
    const Eigen::Vector3d numeric = (project(plus) - project(minus)) / (2.0 * kStep);
    const Eigen::Vector3d x_i = project(s);
    const fm::ImageModel m = fm::image_model(x_i, s.pose.phi, s.pose.theta, s.v_head, params());
    const Eigen::Vector3d analytic = m.a_diag.cwiseProduct(x_i) + m.b * cmd + m.c;
    ASSERT_LT(relative_error(analytic, numeric), kTolerance) << "state " << n;
  }
}

// B_i is singular exactly on the surface (9), where SI of (10) is zero, and the paper's short
// determinant (8) (it drops the B_13 terms, which cancel) equals the full one.
TEST_P(ImageModelSweep, SingularSurfaceIsWhereSiIsZero) {
  std::mt19937_64 rng(GetParam());
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const fm::ImageModelParams p = params();
  const double s_factor = p.intrinsics.fy * p.camera_offset / (p.intrinsics.fx * p.intrinsics.face_width);
  for (int n = 0; n < 1000; ++n) {
    const Eigen::Vector3d x_i(150.0 * u(rng), 110.0 * u(rng), 30.0 + 25.0 * u(rng));
    const double h = x_i.y() + s_factor * x_i.z();
    const double phi_singular = std::atan(p.intrinsics.fy / h);
    const fm::ImageModel on = fm::image_model(x_i, phi_singular, 0.0, Eigen::Vector3d::Zero(), p);
    const double scale = on.b.col(0).norm() * on.b.col(1).norm() * on.b.col(2).norm();
    EXPECT_LT(std::abs(on.b.determinant()) / scale, 1e-9) << "state " << n;
    // px: rounding of terms of ~300 px (clang and gcc round it differently: 5e-9 against 1e-10).
    EXPECT_LT(fm::singularity_index(x_i, phi_singular, p), 1e-7);

    const double phi = 0.6 * u(rng);
    const fm::ImageModel off = fm::image_model(x_i, phi, 0.0, Eigen::Vector3d::Zero(), p);
    const Eigen::Matrix3d& b = off.b;
    const double det8 = b(0, 0) * b(1, 1) * b(2, 2) + b(0, 1) * b(1, 2) * b(2, 0) - b(1, 0) * b(0, 1) * b(2, 2) -
                        b(0, 0) * b(1, 2) * b(2, 1);
    EXPECT_NEAR(det8, b.determinant(), 1e-9 * std::abs(b.determinant()));
    if (fm::singularity_index(x_i, phi, p) > 1.0) {
      EXPECT_GT(std::abs(b.determinant()), 0.0);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Seeds, ImageModelSweep, ::testing::Values(1u, 2u, 3u));

// The errata in docs/model.md, as tests: the formulas as printed disagree with the geometry.
TEST(ImageModelErrata, PrintedB13WithFxDoesNotMatchTheGeometry) {
  std::mt19937_64 rng(7);
  State s = random_state(rng);
  const Eigen::Vector3d x_i = project(s);
  const fm::ImageModel m = fm::image_model(x_i, s.pose.phi, s.pose.theta, s.v_head, params());
  const double kx = x_i.z() / 0.15, ky = 312.0 * x_i.z() / (294.0 * 0.15);
  const double printed_b13 = -(ky * x_i.x() * 0.05 + x_i.x() * x_i.y()) / 294.0;
  const double numeric_b13 = numeric_robot_rate(s, Eigen::Vector3d::UnitZ(), kStep).x();
  EXPECT_NEAR(m.b(0, 2), numeric_b13, 1e-6 * std::abs(numeric_b13));
  EXPECT_GT(std::abs(printed_b13 - numeric_b13), 1e-3 * std::abs(numeric_b13));
  (void)kx;
}

TEST(ImageModelErrata, PrintedXcOffsetAlongXDoesNotGiveThePrintedBc) {
  // With the offset along x_c, as printed in (2), a tilt rate changes z_c by y_c alone, so B_i(3,3)
  // would lack the k_y d_x δy / f_y term that the printed B_c (δy in row 3) puts there. Each
  // geometry is checked at its own image state.
  const Eigen::Vector3d head(0.1, 1.6, 1.5);
  auto check = [&](const Eigen::Vector3d& offset) {
    auto project_with = [&](double phi) {
      const Eigen::Vector3d xc = fm::rotation(phi, 0.0) * (head - Eigen::Vector3d(0, 1.40, 0)) - offset;
      return fm::image_state(xc, intrinsics());
    };
    const double numeric = ((project_with(kStep) - project_with(-kStep)) / (2 * kStep)).z();
    const fm::ImageModel m = fm::image_model(project_with(0.0), 0.0, 0.0, Eigen::Vector3d::Zero(), params());
    return std::abs(numeric - m.b(2, 2)) / std::abs(m.b(2, 2));
  };
  EXPECT_LT(check({0.0, 0.05, 0.0}), 1e-6);
  EXPECT_GT(check({0.05, 0.0, 0.0}), 1e-2);
}

TEST(Kinematics, IntegrateFollowsTheUnicycleArc) {
  fm::RobotPose p;
  // A quarter circle of radius 1 m turning left: from (z, x) = (0, 0) heading +z to (1, 1).
  const fm::RobotPose q = fm::integrate(p, M_PI / 2, M_PI / 2, 0.2, 1.0);
  EXPECT_NEAR(q.z, 1.0, 1e-12);
  EXPECT_NEAR(q.x, 1.0, 1e-12);
  EXPECT_NEAR(q.theta, M_PI / 2, 1e-12);
  EXPECT_NEAR(q.phi, 0.2, 1e-12);
  const fm::RobotPose straight = fm::integrate(p, 0.3, 0.0, 0.0, 2.0);
  EXPECT_NEAR(straight.z, 0.6, 1e-12);
  EXPECT_NEAR(straight.x, 0.0, 1e-12);
}

TEST(Geometry, FaceStraightAheadAtCameraHeightIsCentred) {
  fm::RobotPose pose;
  const Eigen::Vector3d head(0.0, 1.40 + 0.05, 1.1025);
  const Eigen::Vector3d x_i = project({pose, head, Eigen::Vector3d::Zero()});
  EXPECT_NEAR(x_i.x(), 0.0, 1e-12);
  EXPECT_NEAR(x_i.y(), 0.0, 1e-12);
  EXPECT_NEAR(x_i.z(), 40.0, 1e-9);  // f_x F / z_c = 294 * 0.15 / 1.1025
  // A face to the robot's left (world +x) appears left in the image: x_i < 0.
  const Eigen::Vector3d left = project({pose, head + Eigen::Vector3d(0.2, 0.0, 0.0), {}});
  EXPECT_LT(left.x(), 0.0);
  // A face above the camera appears up: y_i > 0.
  const Eigen::Vector3d up = project({pose, head + Eigen::Vector3d(0.0, 0.2, 0.0), {}});
  EXPECT_GT(up.y(), 0.0);
}

}  // namespace

// The quantizer core: the paper's wheel transform, outputs on the device grid, clamping inside
// the limits, δf of (15), and zero speeds for non-finite input.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "facetrack/quantizer_robust_law/quantizer.h"

namespace q = facetrack::quantizer_robust_law;

namespace {

q::QuantizerInput input(double v, double w, double wt) {
  q::QuantizerInput in;
  in.u << v, w, wt;
  in.b = Eigen::Matrix3d::Identity();
  in.x_e << 1.0, 2.0, 3.0;
  return in;
}

TEST(Quantizer, WheelSpeedsFollowTheDifferentialDriveTransform) {
  q::QuantizerConfig c;
  c.mode = q::QuantizationMode::None;
  const q::QuantizerOutput out = q::Quantizer(c).step(input(0.2, 0.5, 0.1));
  EXPECT_DOUBLE_EQ(out.v_left, 0.2 - 0.40 * 0.5 / 2);
  EXPECT_DOUBLE_EQ(out.v_right, 0.2 + 0.40 * 0.5 / 2);
  EXPECT_DOUBLE_EQ(out.w_t, 0.1);
  EXPECT_EQ(out.delta_f_before, 0.0);
}

class QuantizerGrid : public ::testing::TestWithParam<std::uint64_t> {};

TEST_P(QuantizerGrid, RoundingLandsOnTheGridWithinHalfAStep) {
  std::mt19937_64 rng(GetParam());
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  q::QuantizerConfig c;  // Table I steps
  const q::Quantizer quant(c);
  for (int n = 0; n < 100000; ++n) {
    q::QuantizerInput in = input(0.4 * u(rng), 1.0 * u(rng), 0.5 * u(rng));
    in.b = Eigen::Matrix3d::Random();
    in.x_e = Eigen::Vector3d::Random() * 40.0;
    const q::QuantizerOutput out = quant.step(in);
    ASSERT_DOUBLE_EQ(out.v_left, out.left_steps * c.wheel_step);
    ASSERT_DOUBLE_EQ(out.v_right, out.right_steps * c.wheel_step);
    ASSERT_DOUBLE_EQ(out.w_t, out.tilt_steps * c.tilt_step);
    const double vl = std::clamp(out.v_left_ideal, -c.wheel_speed_max, c.wheel_speed_max);
    ASSERT_LE(std::abs(out.v_left - vl), c.wheel_step / 2 + 1e-12);
    ASSERT_LE(std::abs(out.w_t - out.w_t_ideal), c.tilt_step / 2 + 1e-12);
    // δf of (15) from the realised error.
    const double dl = out.v_left - out.v_left_ideal, dr = out.v_right - out.v_right_ideal;
    const Eigen::Vector3d du((dl + dr) / 2, (dr - dl) / c.wheel_base, out.w_t - out.w_t_ideal);
    ASSERT_NEAR(out.delta_f_before, in.x_e.dot(in.b * du), 1e-9);
    ASSERT_DOUBLE_EQ(out.lyapunov, in.x_e.squaredNorm() / 2);
  }
}

INSTANTIATE_TEST_SUITE_P(Seeds, QuantizerGrid, ::testing::Values(31u, 32u));

TEST(Quantizer, ClampsToTheLimitsAndSaysSo) {
  q::QuantizerConfig c;
  c.wheel_step = 0.03;  // 0.5 is not a whole number of steps: the grid point inside the limit wins
  const q::QuantizerOutput out = q::Quantizer(c).step(input(3.0, 0.0, -9.0));
  EXPECT_EQ(out.reason, q::Reason::Clamped);
  EXPECT_LE(std::abs(out.v_left), c.wheel_speed_max);
  EXPECT_LE(std::abs(out.v_right), c.wheel_speed_max);
  EXPECT_NEAR(out.v_left, 16 * 0.03, 1e-12);
  EXPECT_LE(std::abs(out.w_t), c.tilt_rate_max);
}

TEST(Quantizer, NonFiniteInputGivesZeroSpeedsWithAReason) {
  const q::Quantizer quant{q::QuantizerConfig{}};
  for (int field = 0; field < 3; ++field) {
    q::QuantizerInput in = input(0.1, 0.1, 0.1);
    if (field == 0) in.u.y() = std::nan("");
    if (field == 1) in.b(1, 2) = INFINITY;
    if (field == 2) in.x_e.z() = std::nan("");
    const q::QuantizerOutput out = quant.step(in);
    EXPECT_EQ(out.reason, q::Reason::ZeroInvalidInput) << field;
    EXPECT_EQ(out.v_left, 0.0);
    EXPECT_EQ(out.v_right, 0.0);
    EXPECT_EQ(out.w_t, 0.0);
    EXPECT_TRUE(std::isfinite(out.delta_f_before) && std::isfinite(out.lyapunov));
  }
}

}  // namespace

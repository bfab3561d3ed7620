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
  c.mode = q::QuantizationMode::Round;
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
    // δf of (15) from the realised error against the limited ideal.
    const double dl = out.v_left - vl,
                 dr = out.v_right - std::clamp(out.v_right_ideal, -c.wheel_speed_max, c.wheel_speed_max);
    const Eigen::Vector3d du((dl + dr) / 2, (dr - dl) / c.wheel_base, out.w_t - out.w_t_ideal);
    ASSERT_NEAR(out.delta_f_before, in.x_e.dot(in.b * du), 1e-9);
    ASSERT_DOUBLE_EQ(out.lyapunov, in.x_e.squaredNorm() / 2);
  }
}

INSTANTIATE_TEST_SUITE_P(Seeds, QuantizerGrid, ::testing::Values(31u, 32u));

// The robust law (17)-(18) over 10^5 random cases with a fixed seed: afterwards every term of (17)
// is ≥ 0 (so δf ≥ 0), every output is on the ε grid, and no output is more than 2ε from u.
struct RobustCase {
  const char* name;
  q::RobustCondition condition;
};
// Names the case in gtest's messages (ctest names carry no values: NO_PRETTY_VALUES).
void PrintTo(const RobustCase& c, std::ostream* os) { *os << c.name; }

class RobustLawProperty : public ::testing::TestWithParam<RobustCase> {};

TEST_P(RobustLawProperty, HoldsOverRandomCases) {
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  q::QuantizerConfig c;
  c.mode = q::QuantizationMode::Robust;
  c.condition = GetParam().condition;
  const q::Quantizer quant(c);
  int fired = 0, each_fired[3] = {0, 0, 0};
  for (int n = 0; n < 100000; ++n) {
    q::QuantizerInput in;
    // u inside the device limits by at least one step, as the controller's limits leave it.
    in.u << 0.24 * u(rng), 1.2 * u(rng), 0.95 * u(rng);
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) in.b(r, k) = 300.0 * u(rng);
    in.x_e << 40 * u(rng), 30 * u(rng), 10 * u(rng);
    const q::QuantizerOutput out = quant.step(in);
    ASSERT_GE(out.delta_f_after, -1e-9) << n;
    if (c.condition == q::RobustCondition::EachTerm) {
      for (int j = 0; j < 3; ++j) ASSERT_GE(out.terms[j], -1e-12) << n << " term " << j;
    }
    ASSERT_DOUBLE_EQ(out.v_left, out.left_steps * c.wheel_step);
    ASSERT_DOUBLE_EQ(out.v_right, out.right_steps * c.wheel_step);
    ASSERT_DOUBLE_EQ(out.w_t, out.tilt_steps * c.tilt_step);
    ASSERT_LE(std::abs(out.v_left - out.v_left_ideal), 2 * c.wheel_step) << n;
    ASSERT_LE(std::abs(out.v_right - out.v_right_ideal), 2 * c.wheel_step) << n;
    ASSERT_LE(std::abs(out.w_t - out.w_t_ideal), 2 * c.tilt_step) << n;
    // δf after the law equals X_e^T B δu for the moved outputs.
    const double dl = out.v_left - out.v_left_ideal, dr = out.v_right - out.v_right_ideal;
    const Eigen::Vector3d du((dl + dr) / 2, (dr - dl) / c.wheel_base, out.w_t - out.w_t_ideal);
    ASSERT_NEAR(out.delta_f_after, in.x_e.dot(in.b * du), 1e-6 * (1 + std::abs(out.delta_f_after)));
    if (out.robust_branches) ++fired;
    for (int j = 0; j < 3; ++j) each_fired[j] += (out.robust_branches >> j) & 1;
    if (out.delta_f_before >= 0 && c.condition == q::RobustCondition::Total) {
      ASSERT_EQ(out.robust_branches, 0) << "the paper's law acts only when δf < 0";
    }
  }
  // The sweep must exercise the law, every branch of it.
  EXPECT_GT(fired, 10000);
  for (int j = 0; j < 3; ++j) EXPECT_GT(each_fired[j], 1000) << "branch " << j;
}

INSTANTIATE_TEST_SUITE_P(Conditions, RobustLawProperty,
                         ::testing::Values(RobustCase{"each_term", q::RobustCondition::EachTerm},
                                           RobustCase{"total", q::RobustCondition::Total}),
                         [](const auto& case_info) { return std::string(case_info.param.name); });

TEST(Quantizer, PlainRoundingLeavesNegativeTermsTheRobustLawFixes) {
  // Tilt error y_e = -2 px (face above): ideal w_t = 0.01 rad/s rounds to 0 with ε = 0.028,
  // so the face never gets centred. The law moves w_t one step up.
  q::QuantizerInput in;
  in.u << 0.0, 0.0, 0.01;
  in.b << 0, 0, 0, 0, 0, -312, 0, 0, 0;  // ẏ_i = -312 w_t... as B_23 at φ = 0 for y_e
  in.x_e << 0.0, -2.0, 0.0;
  q::QuantizerConfig c;
  c.mode = q::QuantizationMode::Round;
  const q::QuantizerOutput rounded = q::Quantizer(c).step(in);
  EXPECT_EQ(rounded.w_t, 0.0);
  EXPECT_LT(rounded.delta_f_before, 0.0);
  c.mode = q::QuantizationMode::Robust;
  const q::QuantizerOutput robust = q::Quantizer(c).step(in);
  EXPECT_DOUBLE_EQ(robust.w_t, 0.028);
  EXPECT_EQ(robust.robust_branches, q::kBranchTilt);
  EXPECT_GE(robust.delta_f_after, 0.0);
}

TEST(Quantizer, RobustLawRestsInsideItsDeadband) {
  q::QuantizerInput in;
  in.u << 0.0, 0.0, 0.001;
  in.b << 0, 0, 0, 0, 0, -312, 0, 0, 0;
  in.x_e << 0.0, -0.2, 0.0;
  q::QuantizerConfig c;
  c.mode = q::QuantizationMode::Robust;
  EXPECT_NE(q::Quantizer(c).step(in).robust_branches, 0);  // no deadband: the law acts
  c.deadband = 0.3;
  const q::QuantizerOutput rest = q::Quantizer(c).step(in);
  EXPECT_EQ(rest.robust_branches, 0);
  EXPECT_EQ(rest.w_t, 0.0);
  in.x_e.y() = -0.5;  // outside the deadband: it acts again
  EXPECT_NE(q::Quantizer(c).step(in).robust_branches, 0);
}

TEST(Quantizer, ClampsToTheLimitsAndSaysSo) {
  q::QuantizerConfig c;
  c.mode = q::QuantizationMode::Round;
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

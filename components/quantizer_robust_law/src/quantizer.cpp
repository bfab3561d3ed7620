#include "facetrack/quantizer_robust_law/quantizer.h"

#include <algorithm>
#include <cmath>

namespace facetrack::quantizer_robust_law {
namespace {

struct Quantized {
  double value;
  std::int32_t steps;
};

// Clamping first, then the nearest step at or inside the limit.
Quantized quantize(double ideal, double limit, double step, QuantizationMode mode, bool& clamped) {
  const double limited = std::clamp(ideal, -limit, limit);
  clamped = clamped || limited != ideal;
  const double max_steps = std::floor(limit / step);
  const double steps = std::clamp(std::round(limited / step), -max_steps, max_steps);
  if (mode == QuantizationMode::None) return {limited, static_cast<std::int32_t>(steps)};
  return {steps * step, static_cast<std::int32_t>(steps)};
}

}  // namespace

QuantizerOutput Quantizer::step(const QuantizerInput& in) const {
  QuantizerOutput out;
  if (!in.u.allFinite() || !in.b.allFinite() || !in.x_e.allFinite()) {
    out.reason = Reason::ZeroInvalidInput;
    return out;
  }
  const double d = config_.wheel_base;
  out.v_left_ideal = in.u.x() - d * in.u.y() / 2.0;
  out.v_right_ideal = in.u.x() + d * in.u.y() / 2.0;
  out.w_t_ideal = in.u.z();

  bool clamped = false;
  const Quantized l = quantize(out.v_left_ideal, config_.wheel_speed_max, config_.wheel_step, config_.mode, clamped);
  const Quantized r = quantize(out.v_right_ideal, config_.wheel_speed_max, config_.wheel_step, config_.mode, clamped);
  const Quantized t = quantize(out.w_t_ideal, config_.tilt_rate_max, config_.tilt_step, config_.mode, clamped);
  out.v_left = l.value;
  out.v_right = r.value;
  out.w_t = t.value;
  out.left_steps = l.steps;
  out.right_steps = r.steps;
  out.tilt_steps = t.steps;
  out.reason = clamped ? Reason::Clamped : Reason::Ok;

  // The errors are taken against the limited ideal: clamping is the controller's business, the
  // law only answers for rounding.
  const double limit_w = config_.wheel_speed_max, limit_t = config_.tilt_rate_max;
  const Eigen::Vector3d ideal(std::clamp(out.v_left_ideal, -limit_w, limit_w),
                              std::clamp(out.v_right_ideal, -limit_w, limit_w),
                              std::clamp(out.w_t_ideal, -limit_t, limit_t));
  // (17): the coefficient of each channel's error in δf.
  const Eigen::Vector3d gamma = in.b.transpose() * in.x_e;
  const Eigen::Vector3d coeff(gamma.x() / 2.0 - gamma.y() / d, gamma.x() / 2.0 + gamma.y() / d, gamma.z());
  // Evaluated into a Vector3d: an Eigen expression here would outlive its temporary.
  auto errors = [&]() -> Eigen::Vector3d { return Eigen::Vector3d(out.v_left, out.v_right, out.w_t) - ideal; };
  out.terms = coeff.cwiseProduct(errors());
  out.delta_f_before = out.terms.sum();

  const bool act =
      config_.condition == RobustCondition::EachTerm ? (out.terms.array() < 0.0).any() : out.delta_f_before < 0.0;
  const bool resting = config_.deadband > 0.0 && in.x_e.cwiseAbs().maxCoeff() <= config_.deadband;
  if (config_.mode == QuantizationMode::Robust && act && !resting) {
    double* value[3] = {&out.v_left, &out.v_right, &out.w_t};
    std::int32_t* steps[3] = {&out.left_steps, &out.right_steps, &out.tilt_steps};
    const double step[3] = {config_.wheel_step, config_.wheel_step, config_.tilt_step};
    const double limit[3] = {limit_w, limit_w, limit_t};
    const std::uint8_t bit[3] = {kBranchLeft, kBranchRight, kBranchTilt};
    const Eigen::Vector3d err = errors();
    for (int j = 0; j < 3; ++j) {
      if (!(out.terms[j] < 0.0)) continue;
      // (18): one step against the error's sign, so the error changes sign.
      const std::int32_t move = err[j] > 0.0 ? -1 : 1;
      const double moved = (*steps[j] + move) * step[j];
      if (std::abs(moved) > limit[j] + 1e-12) continue;  // no step left beyond the device limit
      *steps[j] += move;
      *value[j] = moved;
      out.robust_branches |= bit[j];
    }
    out.terms = coeff.cwiseProduct(errors());
  }
  out.delta_f_after = out.terms.sum();
  out.lyapunov = in.x_e.squaredNorm() / 2.0;
  return out;
}

}  // namespace facetrack::quantizer_robust_law

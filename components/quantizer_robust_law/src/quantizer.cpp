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
  const Quantized l = quantize(out.v_left_ideal, config_.wheel_speed_max, config_.wheel_step,
                               config_.mode, clamped);
  const Quantized r = quantize(out.v_right_ideal, config_.wheel_speed_max, config_.wheel_step,
                               config_.mode, clamped);
  const Quantized t =
      quantize(out.w_t_ideal, config_.tilt_rate_max, config_.tilt_step, config_.mode, clamped);
  out.v_left = l.value;
  out.v_right = r.value;
  out.w_t = t.value;
  out.left_steps = l.steps;
  out.right_steps = r.steps;
  out.tilt_steps = t.steps;
  out.reason = clamped ? Reason::Clamped : Reason::Ok;

  // δu in (v, w, w_t) from the wheel errors, then δf of (15).
  const double dl = out.v_left - out.v_left_ideal, dr = out.v_right - out.v_right_ideal;
  const Eigen::Vector3d du((dl + dr) / 2.0, (dr - dl) / d, out.w_t - out.w_t_ideal);
  out.delta_f_before = in.x_e.dot(in.b * du);
  out.delta_f_after = out.delta_f_before;
  out.lyapunov = in.x_e.squaredNorm() / 2.0;
  return out;
}

}  // namespace facetrack::quantizer_robust_law

#include "facetrack/quantizer_robust_law/convert.h"

namespace facetrack::quantizer_robust_law {

static_assert(static_cast<int>(Reason::ZeroInvalidInput) == msg::QUANTIZER_ZERO_INVALID_INPUT);
static_assert(static_cast<int>(Reason::Clamped) == msg::QUANTIZER_CLAMPED);

QuantizerInput to_core(const msg::TrackingCommand& cmd) {
  QuantizerInput in;
  in.u << cmd.v(), cmd.w(), cmd.w_t();
  in.x_e << cmd.x_e(), cmd.y_e(), cmd.d_e();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) in.b(r, c) = cmd.b_i()[static_cast<std::size_t>(3 * r + c)];
  return in;
}

msg::WheelCommand to_msg(const QuantizerOutput& out, std::int64_t stamp_ns, std::uint32_t seq) {
  msg::WheelCommand w;
  w.stamp_ns(stamp_ns);
  w.seq(seq);
  w.v_left(out.v_left);
  w.v_right(out.v_right);
  w.w_t(out.w_t);
  w.left_steps(out.left_steps);
  w.right_steps(out.right_steps);
  w.tilt_steps(out.tilt_steps);
  w.v_left_ideal(out.v_left_ideal);
  w.v_right_ideal(out.v_right_ideal);
  w.w_t_ideal(out.w_t_ideal);
  w.delta_f_before(out.delta_f_before);
  w.delta_f_after(out.delta_f_after);
  w.lyapunov(out.lyapunov);
  w.robust_branches(out.robust_branches);
  w.reason(static_cast<msg::QuantizerReason>(out.reason));
  return w;
}

QuantizerOutput to_core(const msg::WheelCommand& w) {
  QuantizerOutput out;
  out.v_left = w.v_left();
  out.v_right = w.v_right();
  out.w_t = w.w_t();
  out.left_steps = w.left_steps();
  out.right_steps = w.right_steps();
  out.tilt_steps = w.tilt_steps();
  out.v_left_ideal = w.v_left_ideal();
  out.v_right_ideal = w.v_right_ideal();
  out.w_t_ideal = w.w_t_ideal();
  out.delta_f_before = w.delta_f_before();
  out.delta_f_after = w.delta_f_after();
  out.lyapunov = w.lyapunov();
  out.robust_branches = w.robust_branches();
  out.reason = static_cast<Reason>(w.reason());
  return out;
}

}  // namespace facetrack::quantizer_robust_law

#include "facetrack/quantizer_robust_law/convert.h"

#include "facetrack/runtime/convert.h"

namespace facetrack::quantizer_robust_law {

static_assert(static_cast<int>(Reason::ZeroInvalidInput) == msg::QUANTIZER_ZERO_INVALID_INPUT);
static_assert(static_cast<int>(Reason::Clamped) == msg::QUANTIZER_CLAMPED);

namespace {

// Every field a WheelCommand carries, both ways. (17)'s terms stay in the core.
constexpr auto wheel_fields = [](auto& w, auto& out, auto copy) {
  copy(w.v_left(), out.v_left), copy(w.v_right(), out.v_right), copy(w.w_t(), out.w_t);
  copy(w.left_steps(), out.left_steps), copy(w.right_steps(), out.right_steps), copy(w.tilt_steps(), out.tilt_steps);
  copy(w.v_left_ideal(), out.v_left_ideal), copy(w.v_right_ideal(), out.v_right_ideal);
  copy(w.w_t_ideal(), out.w_t_ideal);
  copy(w.delta_f_before(), out.delta_f_before), copy(w.delta_f_after(), out.delta_f_after);
  copy(w.lyapunov(), out.lyapunov), copy(w.robust_branches(), out.robust_branches), copy(w.reason(), out.reason);
};

}  // namespace

QuantizerInput to_core(const msg::TrackingCommand& cmd) {
  QuantizerInput in;
  in.u << cmd.v(), cmd.w(), cmd.w_t();
  in.x_e << cmd.x_e(), cmd.y_e(), cmd.d_e();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) in.b(r, c) = cmd.b_i()[static_cast<std::size_t>(3 * r + c)];
  return in;
}

msg::WheelCommand to_msg(const QuantizerOutput& out, std::int64_t stamp_ns, std::uint32_t seq) {
  return runtime::stamped_message<msg::WheelCommand>(out, stamp_ns, seq, wheel_fields);
}

QuantizerOutput to_core(const msg::WheelCommand& w) { return runtime::core_of<QuantizerOutput>(w, wheel_fields); }

}  // namespace facetrack::quantizer_robust_law

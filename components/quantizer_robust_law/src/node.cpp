#include "facetrack/quantizer_robust_law/node.h"

namespace facetrack::quantizer_robust_law {

static_assert(static_cast<int>(Reason::ZeroInvalidInput) == msg::QUANTIZER_ZERO_INVALID_INPUT);
static_assert(static_cast<int>(Reason::Clamped) == msg::QUANTIZER_CLAMPED);

using runtime::TopicKind;

QuantizerNode::QuantizerNode(const runtime::RunContext& ctx, const QuantizerConfig& config)
    : Component("quantizer_robust_law", ctx),
      core_(config),
      commands_(wakeup_),
      wheel_writer_(participant_, topics_.wheel_command, TopicKind::Pipeline),
      wheel_csv_(ctx.run_dir, "wheel_command") {
  command_reader_ = std::make_unique<runtime::Reader<msg::TrackingCommandPubSubType>>(
      participant_, topics_.tracking_command, TopicKind::Pipeline,
      [this](const msg::TrackingCommand& s) { commands_.push(s); });
}

QuantizerNode::~QuantizerNode() {
  request_stop();
  join();
  command_reader_.reset();
}

void QuantizerNode::run() {
  auto last_progress = std::chrono::steady_clock::now();
  while (!stopping()) {
    msg::TrackingCommand cmd;
    if (!commands_.pop(cmd)) {
      check_stall(last_progress);
      wait_for_input(std::chrono::milliseconds(100));
      continue;
    }
    ++samples_in_;
    if (answered_any_ && cmd.seq() == last_wheel_.seq()) {
      wheel_writer_.write(last_wheel_);  // a re-sent command: re-send its answer
      continue;
    }
    answer(cmd);
    last_progress = std::chrono::steady_clock::now();
    if (ctx_.lockstep() && cmd.seq() + 1 >= ctx_.frames) return;
  }
}

void QuantizerNode::answer(const msg::TrackingCommand& cmd) {
  QuantizerInput in;
  in.u << cmd.v(), cmd.w(), cmd.w_t();
  in.x_e << cmd.x_e(), cmd.y_e(), cmd.d_e();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) in.b(r, c) = cmd.b_i()[static_cast<std::size_t>(3 * r + c)];
  const QuantizerOutput out = core_.step(in);
  if (out.reason == Reason::ZeroInvalidInput) {
    ++samples_dropped_;
    warn_throttled(invalid_throttle_,
                   "TrackingCommand seq {} has a non-finite u, B_i or X_e; commanding zero wheel speeds",
                   cmd.seq());
  }

  msg::WheelCommand w;
  w.stamp_ns(cmd.stamp_ns());
  w.seq(cmd.seq());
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
  wheel_writer_.write(w);
  wheel_csv_.write(w);
  last_wheel_ = w;
  answered_any_ = true;
  ++samples_out_;
}

}  // namespace facetrack::quantizer_robust_law

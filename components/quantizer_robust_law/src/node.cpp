#include "facetrack/quantizer_robust_law/node.h"

#include "facetrack/quantizer_robust_law/convert.h"

namespace facetrack::quantizer_robust_law {

QuantizerNode::QuantizerNode(const runtime::RunContext& ctx, const QuantizerConfig& config)
    : Component("quantizer_robust_law", ctx),
      core_(config),
      commands_(input<msg::TrackingCommand>()),
      wheels_(output<msg::WheelCommand>()) {}

void QuantizerNode::run() {
  while (!stopping()) {
    msg::TrackingCommand cmd;
    if (!commands_.pop(cmd)) {
      idle();
      continue;
    }
    ++samples_in_;
    if (wheels_.answered(cmd.seq())) {
      wheels_.resend();  // a re-sent command: re-send its answer
      continue;
    }
    const QuantizerOutput out = core_.step(to_core(cmd));
    if (out.reason == Reason::ZeroInvalidInput) {
      ++samples_dropped_;
      warn_throttled(invalid_throttle_,
                     "TrackingCommand seq {} has a non-finite u, B_i or X_e; commanding zero wheel speeds", cmd.seq());
    }
    wheels_.publish(to_msg(out, cmd.stamp_ns(), cmd.seq()));
    progress();
    if (last_frame(cmd.seq())) return;
  }
}

}  // namespace facetrack::quantizer_robust_law

// The quantizer_robust_law participant: the thin DDS adapter around Quantizer.
//
// Inputs:  TrackingCommand.   Outputs: WheelCommand, one per TrackingCommand.
// A command whose u, B_i or X_e is non-finite becomes zero wheel speeds with reason
// QUANTIZER_ZERO_INVALID_INPUT, and a throttled warning.
#pragma once

#include "facetrack/quantizer_robust_law/quantizer.h"
#include "facetrack/runtime/component.h"

namespace facetrack::quantizer_robust_law {

class QuantizerNode : public runtime::Component {
 public:
  QuantizerNode(const runtime::RunContext& ctx, const QuantizerConfig& config);

 private:
  void run() override;

  Quantizer core_;
  runtime::Input<msg::TrackingCommand>& commands_;
  runtime::Output<msg::WheelCommand>& wheels_;
  runtime::Throttle invalid_throttle_;
};

}  // namespace facetrack::quantizer_robust_law

// The quantizer_robust_law participant: the thin DDS adapter around Quantizer.
//
// Inputs:  TrackingCommand.   Outputs: WheelCommand, one per TrackingCommand.
// A command whose u, B_i or X_e is non-finite becomes zero wheel speeds with reason
// QUANTIZER_ZERO_INVALID_INPUT, and a throttled warning.
#pragma once

#include <memory>

#include "facetrack/quantizer_robust_law/quantizer.h"
#include "facetrack/runtime/component.h"

namespace facetrack::quantizer_robust_law {

class QuantizerNode : public runtime::Component {
 public:
  QuantizerNode(const runtime::RunContext& ctx, const QuantizerConfig& config);
  ~QuantizerNode() override;

 private:
  void run() override;
  void answer(const msg::TrackingCommand& cmd);

  Quantizer core_;
  runtime::GuardedQueue<msg::TrackingCommand, 64> commands_;
  runtime::Writer<msg::WheelCommandPubSubType> wheel_writer_;
  runtime::CsvRecorder wheel_csv_;
  runtime::Throttle invalid_throttle_;
  msg::WheelCommand last_wheel_{};
  bool answered_any_ = false;
  std::unique_ptr<runtime::Reader<msg::TrackingCommandPubSubType>> command_reader_;
};

}  // namespace facetrack::quantizer_robust_law

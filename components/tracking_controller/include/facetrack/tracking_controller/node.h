// The tracking_controller participant: the thin DDS adapter around TrackingController.
//
// Inputs:  FaceObservation, RobotState (φ, θ), and PersonState (only with velocity_source truth).
// Outputs: TrackingCommand, one per FaceObservation, and one progress line per second of run time.
//
// In lockstep frame k is answered once RobotState k (the state when the frame is delivered) has
// arrived, so the run does not depend on which topic's sample arrives first. The pose used is the
// one at the frame's capture time, interpolated from the RobotState history: with a camera delay
// the latest pose is not the one the image was taken from. In real time, when no RobotState has
// come for max_state_age (on this host's clock), every frame is answered with zero (STOPPED) and
// the status is DEGRADED until a fresh state comes: a stalled driver's last pose is never steered
// by.
#pragma once

#include "facetrack/runtime/component.h"
#include "facetrack/tracking_controller/controller.h"

namespace facetrack::tracking_controller {

class TrackingControllerNode : public runtime::Component {
 public:
  TrackingControllerNode(const runtime::RunContext& ctx, const TrackingControllerConfig& config);

 private:
  void run() override;
  // Answers `obs` with the given state (nullptr: none yet) and person truth.
  void answer(const msg::FaceObservation& obs, const model::RobotPose* pose, const msg::PersonState* person);
  // The pose at `stamp_ns`, interpolated between the two states around it; false when the history
  // does not reach back that far.
  bool pose_at(std::int64_t stamp_ns, model::RobotPose& pose) const;
  void log_progress(const msg::FaceObservation& obs, const ControllerOutput& out);
  // Real time: whether no state has come for max_state_age; answers `obs` with zero then.
  bool refuse_stale_state(const msg::FaceObservation& obs, const msg::RobotState* state);

  TrackingController core_;
  runtime::Input<msg::FaceObservation>& observations_;
  runtime::Input<msg::RobotState>& states_;
  runtime::Input<msg::PersonState>* persons_;  // velocity_source truth only
  runtime::Output<msg::TrackingCommand>& commands_;
  runtime::History<msg::RobotState, 128> state_history_;
  runtime::History<msg::PersonState, 64> person_history_;
  runtime::Throttle invalid_throttle_;
  runtime::Throttle stale_throttle_;
  bool stale_ = false;                                     // answering with zero for want of a fresh RobotState
  std::chrono::steady_clock::time_point last_state_at_{};  // when the newest RobotState came
  std::int64_t first_stamp_ns_ = -1;
  std::int64_t last_progress_second_ = -1;
};

}  // namespace facetrack::tracking_controller

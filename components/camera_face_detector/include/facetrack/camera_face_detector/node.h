// The camera_face_detector participant: the thin DDS adapter around an ObservationSource.
//
// Inputs:  RobotState (sim sources project from the robot pose at the capture time).
// Outputs: FaceObservation at the camera rate, and PersonState (sim ground truth).
// Lockstep: frame k is taken when RobotState k (the pose at t_k = k / rate) has arrived.
#pragma once

#include <memory>
#include <mutex>

#include "facetrack/camera_face_detector/camera_config.h"
#include "facetrack/runtime/component.h"

namespace facetrack::camera_face_detector {

class CameraFaceDetectorNode : public runtime::Component {
 public:
  CameraFaceDetectorNode(const runtime::RunContext& ctx, const CameraConfig& config);

 private:
  void run() override;
  bool has_gui() const override { return config_.view; }
  void pump_gui() override;
  void close_gui() override;
  void take_frame(std::uint32_t seq, std::int64_t stamp_ns, std::int64_t run_time_ns, const model::RobotPose& pose);
  void show(const FaceMeasurement& m);

  CameraConfig config_;
  SimProjectionSource truth_;  // the simulated person's ground truth (sim and render sources)
  std::unique_ptr<ObservationSource> source_;
  runtime::Input<msg::RobotState>& states_;
  runtime::Output<msg::FaceObservation>& observations_;
  runtime::Output<msg::PersonState>& persons_;
  // The overlay's SI, mode and commands come from the controller's latest TrackingCommand.
  runtime::Input<msg::TrackingCommand, 8>* commands_ = nullptr;  // --view, --record-video only
  runtime::History<msg::RobotState, 128> state_history_;
  runtime::Throttle fault_throttle_, skip_throttle_;
  msg::TrackingCommand last_command_{};
  cv::VideoWriter video_;
  cv::Mat canvas_;
  // --view: the loop leaves each overlaid frame here; the main thread shows it (pump_gui).
  std::mutex view_mutex_;
  cv::Mat view_frame_, shown_frame_;
  std::uint64_t view_seq_ = 0, shown_seq_ = 0, shown_ = 0;
};

}  // namespace facetrack::camera_face_detector

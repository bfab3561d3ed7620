// The camera_face_detector participant: the thin DDS adapter around an ObservationSource.
//
// Inputs:  RobotState (sim sources project from the robot pose at the capture time).
// Outputs: FaceObservation at the camera rate, PersonState (sim ground truth), and camera_image
//          (foxglove::CompressedImage: the frame with its overlay, JPEG, at image_rate; sim sources
//          draw the projected face box on a grey frame). In real time the image is encoded and
//          published by a thread of its own, after the frame's observation is out: the loop only
//          hands the overlay's numbers (and a device's frame, copied) to a slot the encoder takes
//          the newest from (never a queue), and the encoder draws, so the observations' latency
//          does not change. In lockstep it is encoded in the loop, so a run
//          publishes the same images every time.
// Lockstep: frame k is taken when RobotState k (the pose at t_k = k / rate) has arrived.
#pragma once

#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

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
  void show(const FaceMeasurement& m, std::int64_t stamp_ns);
  // camera_image: the loop hands the overlay's numbers over, with a device's frame or a frame
  // already drawn (`drawn`: for --view or --record-video); the encoder thread draws and publishes.
  void offer_image(const cv::Mat* frame, bool drawn, std::int64_t stamp_ns);
  void encode_images();
  void publish_image(const cv::Mat& frame, std::int64_t stamp_ns);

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
  Overlay overlay_;  // this frame's, kept so its mode string's buffer is reused
  cv::VideoWriter video_;
  cv::Mat canvas_;
  // --view: the loop leaves each overlaid frame here; the main thread shows it (pump_gui).
  std::mutex view_mutex_;
  cv::Mat view_frame_, shown_frame_;
  std::uint64_t view_seq_ = 0, shown_seq_ = 0, shown_ = 0;
  // camera_image (image_rate > 0).
  runtime::Output<foxglove::CompressedImage>* images_ = nullptr;
  std::int64_t image_period_ns_ = 0, next_image_ns_ = 0;
  std::mutex image_mutex_;
  std::condition_variable image_cv_;
  struct ImageJob {
    cv::Mat frame;           // the device's frame, or the frame drawn (drawn); else the encoder's canvas
    bool has_frame = false;  // false: the source has no frame (grey)
    bool drawn = false;
    Overlay overlay;
    std::int64_t stamp_ns = 0;
  };
  ImageJob image_slot_, image_work_;  // the newest image offered, and the one being encoded
  bool image_ready_ = false, image_stop_ = false;
  std::vector<unsigned char> jpeg_;
  foxglove::CompressedImage image_msg_;
  runtime::Throttle image_throttle_;
};

}  // namespace facetrack::camera_face_detector

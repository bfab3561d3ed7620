// The camera_face_detector participant: the thin DDS adapter around an ObservationSource.
//
// Inputs:  RobotState (sim sources project from the robot pose at the capture time).
// Outputs: FaceObservation at the camera rate, and PersonState (sim ground truth).
// Lockstep: frame k is taken when RobotState k (the pose at t_k = k / rate) has arrived.
#pragma once

#include <memory>
#include <mutex>

#include "facetrack/camera_face_detector/pipeline.h"
#include "facetrack/camera_face_detector/source.h"
#include "facetrack/runtime/component.h"

namespace facetrack::camera_face_detector {

struct CameraConfig {
  std::string source = "sim";    // sim | render | camera | video | image
  std::string input;             // camera: device index or path; video/image: the file(s)
  DetectorConfig detector;       // render, camera, video, image
  RenderConfig render;
  double rate = 30.0;            // Hz
  CameraModel camera;
  model::RobotGeometry geometry;
  PersonConfig person;           // sim source
  double pixel_noise = 0.0;      // px, standard deviation, sim source
  std::uint64_t seed = 1;
  // Sim source, lockstep: frames reach the controller this many camera periods after capture
  // (a delay in s rounded to whole frames), stamped with their capture time.
  std::uint32_t delay_frames = 0;
  double occlusion_start = -1.0;   // s; the face is hidden from here (negative: never)
  double occlusion_duration = 0.0; // s
  bool view = false;               // a window with the overlay (needs a display)
  std::string record_video;        // write the overlay to this video file (.avi, MJPG)
  Eigen::Vector3d desired{0.0, 0.0, 40.0};  // px, X_f, drawn in the overlay
};

class CameraFaceDetectorNode : public runtime::Component {
 public:
  CameraFaceDetectorNode(const runtime::RunContext& ctx, const CameraConfig& config);
  ~CameraFaceDetectorNode() override;

 private:
  void run() override;
  bool has_gui() const override { return config_.view; }
  void pump_gui() override;
  void close_gui() override;
  void take_frame(std::uint32_t seq, std::int64_t stamp_ns, std::int64_t run_time_ns,
                  const model::RobotPose& pose);

  CameraConfig config_;
  std::unique_ptr<SimProjectionSource> sim_;  // person ground truth (sim and render sources)
  std::unique_ptr<ObservationSource> source_;
  runtime::GuardedQueue<msg::RobotState, 64> states_;
  runtime::History<msg::RobotState, 128> state_history_;
  runtime::Writer<msg::FaceObservationPubSubType> observation_writer_;
  runtime::Writer<msg::PersonStatePubSubType> person_writer_;
  runtime::CsvRecorder observation_csv_;
  runtime::CsvRecorder person_csv_;
  runtime::Throttle fault_throttle_;
  void show(const FaceMeasurement& m);
  // The overlay's SI, mode and commands come from the controller's latest TrackingCommand.
  runtime::GuardedQueue<msg::TrackingCommand, 8> commands_;
  msg::TrackingCommand last_command_{};
  cv::VideoWriter video_;
  cv::Mat canvas_;
  // --view: the loop leaves each overlaid frame here; the main thread shows it (pump_gui).
  std::mutex view_mutex_;
  cv::Mat view_frame_, shown_frame_;
  std::uint64_t view_seq_ = 0, shown_seq_ = 0, shown_ = 0;
  std::unique_ptr<runtime::Reader<msg::TrackingCommandPubSubType>> command_reader_;
  msg::FaceObservation last_observation_{};
  msg::PersonState last_person_{};
  std::unique_ptr<runtime::Reader<msg::RobotStatePubSubType>> state_reader_;
};

}  // namespace facetrack::camera_face_detector

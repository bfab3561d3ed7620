// The real camera pipeline: frames from a source, a detector, the tracker, and the measurement the
// controller needs. Also the image-in-the-loop source, which renders frames of a real face photo
// from the simulated poses so the real detector runs inside the simulated loop.
//
// Inputs:  a frame source (webcam, video, images) or, for render, the robot pose and the person.
// Outputs: FaceMeasurement (X_i in px with the paper's signs, the box, confidence, track id,
//          face count), and counters of skipped frames.
#pragma once

#include <array>
#include <memory>
#include <string>

#include "facetrack/camera_face_detector/blazeface.h"
#include "facetrack/camera_face_detector/cascade.h"
#include "facetrack/camera_face_detector/detector.h"
#include "facetrack/camera_face_detector/source.h"
#include "facetrack/camera_face_detector/tracker.h"

namespace facetrack::camera_face_detector {

// Detector(s) and tracker over frames; throws DetectorError at construction for a missing or
// wrong-shaped model or cascade.
class FramePipeline {
 public:
  FramePipeline(const DetectorConfig& config, const CameraModel& camera);
  // An 8-bit gray or BGRA frame is converted to BGR first (a camera may deliver either). Frames
  // of another size than the camera's, of another type, or empty are skipped and counted.
  FaceMeasurement process(const cv::Mat& frame, double t);
  std::uint64_t skipped() const { return skipped_; }
  // Why the last skipped frame was skipped ("empty frame", "640x480 frame; the camera is
  // 320x240", ...), or "".
  const std::string& skip_reason() const { return skip_reason_; }

 private:
  CameraModel camera_;
  Detectors detectors_;
  std::unique_ptr<FaceTracker> tracker_;
  std::uint64_t skipped_ = 0;
  std::string skip_reason_;
  cv::Mat converted_;  // a gray or BGRA frame as BGR; reused, so a steady camera allocates once
};

// Frames from a webcam (V4L2 through OpenCV: a device index or path), a video file, or images,
// through the pipeline. The pose is not needed. A camera that is missing or busy is reported by
// error() and retried every second; until then every frame is "no face".
class CaptureSource : public ObservationSource {
 public:
  // kind: camera | video | image. `input` is the device ("0", "/dev/video0") or the file(s).
  CaptureSource(const std::string& kind, const std::string& input, const CameraModel& camera, double fps,
                const DetectorConfig& detector);
  FaceMeasurement observe(std::int64_t stamp_ns, const model::RobotPose& pose) override;
  bool needs_pose() const override { return false; }
  const std::string& error() const override { return error_; }
  std::uint64_t skipped() const override { return pipeline_.skipped(); }
  const std::string& skip_reason() const override { return pipeline_.skip_reason(); }
  const cv::Mat* frame() const override { return &frame_; }

 private:
  bool open();
  std::string kind_, input_;
  CameraModel camera_;
  double fps_;
  FramePipeline pipeline_;
  std::unique_ptr<FileSource> file_;
  cv::VideoCapture capture_;
  cv::Mat frame_;
  std::string error_;
  double last_attempt_ = -1e9;
};

// What a person watching sees: the frame with the detected box, the desired box (X_f), the error
// vector between them, and SI, the mode and the commands.
struct Overlay {
  bool detected = false;
  FaceBox box;
  double si = 0.0;
  std::string mode;
  double v = 0.0, w = 0.0, w_t = 0.0;
};
void draw_overlay(cv::Mat& frame, const CameraModel& camera, const Eigen::Vector3d& desired, const Overlay& o);

// The image-in-the-loop source: a background photo, and the face photo as a planar billboard of
// width face_extent at the head, turned with the person's heading, perspective-projected through
// the intrinsics; optional blur, brightness and pixel noise (seeded), in that order, as a lens,
// an exposure and a sensor would add them. Frame delay is the node's `delay`.
struct RenderConfig {
  std::string background = "messi5.jpg";           // photo path (any size; resized to the frame)
  std::array<int, 4> background_crop{0, 0, 0, 0};  // px [x, y, w, h] of the photo to use; w = 0: all
  bool face_camera = true;             // the person looks at the robot; false: the face turns with the heading
  std::string face = "astronaut.png";  // photo path
  double face_left = 178, face_top = 68, face_width = 94, face_height = 114;  // the face in it, px
  // A photo held beside the face (a cat, say: something a detector may take for a face), whole,
  // as a billboard `companion_width` m wide whose centre is `companion_offset` m to the person's
  // right of the face's centre. "": none.
  std::string companion;
  double companion_width = 0.25;
  double companion_offset = 0.3;
  double face_hidden_from = -1.0, face_hidden_until = -1.0;  // s: the face is not drawn (a hand over it)
  double noise = 0.0;                                        // px std of Gaussian pixel noise (0-255 scale)
  double blur = 0.0;                                         // px, Gaussian blur sigma
  double brightness = 1.0;                                   // gain on every pixel, saturating (0.5: a dim room)
  std::uint64_t seed = 1;
};

inline void declare(config::Fields& f, RenderConfig& c) {
  f.field("background", c.background, "", {}, "background photo (in detector.data_dir unless absolute)");
  std::vector<std::vector<double>> crop;
  if (c.background_crop[2] > 0)
    crop = {{double(c.background_crop[0]), double(c.background_crop[1]), double(c.background_crop[2]),
             double(c.background_crop[3])}};
  f.rows(config::Key{"background_crop", "px", {}, "at most one row [x, y, w, h] of the photo to use; []: all"}, crop,
         4);
  if (f.reading()) {
    if (crop.size() > 1) f.fail("background_crop", "must be one row [x, y, w, h]");
    if (crop.size() == 1)
      c.background_crop = {static_cast<int>(crop[0][0]), static_cast<int>(crop[0][1]), static_cast<int>(crop[0][2]),
                           static_cast<int>(crop[0][3])};
  }
  f.option("facing", c.face_camera, {{"camera", true}, {"heading", false}},
           "camera: the person looks at the robot | heading: the face turns with the walking direction");
  f.field("face", c.face, "", {}, "face photo (in detector.data_dir unless absolute)");
  Eigen::Vector3d box(c.face_left, c.face_top, c.face_width);
  f.field("face_box_left_top_width", box, "px", config::non_negative(), "the face in the face photo");
  c.face_left = box.x(), c.face_top = box.y(), c.face_width = box.z();
  f.field("face_box_height", c.face_height, "px", config::positive(), "");
  f.field("companion", c.companion, "", {},
          "a photo held beside the face, e.g. a cat (in detector.data_dir unless absolute); \"\": none");
  f.field("companion_width", c.companion_width, "m", config::in_range(0.01, 2.0), "the companion photo's width");
  f.field("companion_offset", c.companion_offset, "m", config::in_range(-3.0, 3.0),
          "from the face's centre to the companion's, to the person's right");
  f.field("face_hidden_from", c.face_hidden_from, "s", {}, "the face is not drawn from here (< 0: never)");
  f.field("face_hidden_until", c.face_hidden_until, "s", {}, "to here (the companion still is)");
  f.field("noise", c.noise, "", config::non_negative(), "Gaussian pixel noise, std on the 0-255 scale");
  f.field("blur", c.blur, "px", config::non_negative(), "Gaussian blur sigma");
  f.field("brightness", c.brightness, "", config::in_range(0.05, 4.0), "gain on every pixel (0.5: a dim room)");
}

class RenderSource : public ObservationSource {
 public:
  RenderSource(const CameraModel& camera, const model::RobotGeometry& geometry, const PersonConfig& person,
               const RenderConfig& render, const DetectorConfig& detector);
  FaceMeasurement observe(std::int64_t stamp_ns, const model::RobotPose& pose) override;
  bool needs_pose() const override { return true; }
  const cv::Mat* frame() const override { return &frame_; }
  std::uint64_t skipped() const override { return pipeline_.skipped(); }
  // Renders the frame at `t` without detecting (tests, --view).
  void render(double t, const model::RobotPose& pose);

 private:
  // A photo on a billboard of w x h m centred at `centre`, turned to yaw `heading`.
  void draw_billboard(const cv::Mat& photo, const Eigen::Vector3d& centre, double heading, double w, double h,
                      const model::RobotPose& pose);
  CameraModel camera_;
  model::RobotGeometry geometry_;
  PersonConfig person_;
  RenderConfig config_;
  cv::Mat background_, face_, companion_, frame_;
  double extent_w_ = 0, extent_h_ = 0;  // m: the billboard, so the face itself is F wide
  FramePipeline pipeline_;
  std::mt19937_64 rng_;
};

}  // namespace facetrack::camera_face_detector

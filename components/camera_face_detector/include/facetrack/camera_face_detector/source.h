// Where face observations come from, and the seams for real cameras and detectors.
//
// Inputs:  a capture time (ns) and the robot pose at that time (sim sources only).
// Outputs: FaceMeasurement: the image state X_i = (x_i, y_i, d_x) in px with the paper's signs
//          (right and up positive, relative to the principal point) and the pixel box.
#pragma once

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include <array>
#include <cstdint>
#include <random>
#include <string>

#include "facetrack/camera_face_detector/person.h"
#include "facetrack/model/geometry.h"
#include "facetrack/runtime/config_schema.h"

namespace facetrack::camera_face_detector {

struct CameraModel {
  model::Intrinsics intrinsics;  // f_x, f_y in px, F in m
  int width = 320;               // px
  int height = 240;              // px
  double cx = 160.0;             // px, principal point column
  double cy = 120.0;             // px, principal point row
  std::string calibration;       // an OpenCV calibration file that set the values above, or ""
};

// With a calibration file: reads it into `c`, and refuses fx, fy, cx, cy, width and height beside it.
void apply_calibration(config::Fields& f, CameraModel& c);

// Its keys: the deployment's `camera:` section.
inline void declare(config::Fields& f, CameraModel& c) {
  f.field("calibration", c.calibration, "", {},
          "an OpenCV calibration file (camera_matrix, image_width/height): it then sets fx, fy, cx, cy, "
          "width and height, which must be unset (null)");
  if (!c.calibration.empty()) {
    // The file sets the image size and intrinsics, as it will again when a printout is read back.
    if (f.reading()) apply_calibration(f, c);
  } else {
    f.field("width", c.width, "px", config::positive(), "");
    f.field("height", c.height, "px", config::positive(), "");
    f.field("fx", c.intrinsics.fx, "px", config::positive(), "Table I");
    f.field("fy", c.intrinsics.fy, "px", config::positive(), "Table I");
    if (f.reading()) c.cx = c.width / 2.0, c.cy = c.height / 2.0;  // the default: the image centre
    f.field("cx", c.cx, "px", config::in_range(0.0, c.width), "principal point column (default: width / 2)");
    f.field("cy", c.cy, "px", config::in_range(0.0, c.height), "principal point row (default: height / 2)");
  }
  f.field("face_width", c.intrinsics.face_width, "m", config::positive(), "F: the user's face width (Table I)");
}

struct FaceMeasurement {
  bool detected = false;
  Eigen::Vector3d x_i = Eigen::Vector3d::Zero();    // px
  double left = 0, top = 0, width = 0, height = 0;  // px box, rows down
  double confidence = 0.0;
  std::int32_t track_id = -1;
  std::uint32_t face_count = 0;
};

// Pixel box to the paper's image state, and back.
Eigen::Vector3d image_state_from_box(const CameraModel& cam, double left, double top, double width, double height);

// Produces one measurement per frame.
class ObservationSource {
 public:
  virtual ~ObservationSource() = default;
  virtual FaceMeasurement observe(std::int64_t stamp_ns, const model::RobotPose& pose) = 0;
  // True when the source needs the robot pose (a simulator); a real camera does not.
  virtual bool needs_pose() const = 0;
  // The last frame, for the overlay; nullptr for sources without images (sim).
  virtual const cv::Mat* frame() const { return nullptr; }
  // Why the device is failing now (a missing camera), or "".
  // A reference, so the camera loop copies nothing per frame.
  virtual const std::string& error() const {
    static const std::string none;
    return none;
  }
  // Frames skipped (wrong size or type), and why the last one was.
  virtual std::uint64_t skipped() const { return 0; }
  virtual const std::string& skip_reason() const {
    static const std::string none;
    return none;
  }
};

// Seams for the real pipeline (camera issue): a frame source yields timestamped images, a detector
// finds faces in them. They are declared here so the sim source and the real one share a shape.
struct FaceBox {
  double left = 0, top = 0, width = 0, height = 0;  // px
  double confidence = 0.0;
  // BlazeFace's six landmarks, px, as x0, y0, x1, y1, ...: the person's right eye (on the image's
  // left in an upright face), left eye, nose tip, mouth, right ear, left ear. Cascades give none.
  bool landmarks = false;
  std::array<double, 12> points{};
};

// The head's roll in the image (rad, positive clockwise on screen: y is down), from the eyes;
// 0 without landmarks.
double roll_of(const FaceBox& b);
// The upright box around `b` turned by its roll about its centre: the image region a tilted head
// covers (b itself within 10 degrees of upright, or without landmarks).
FaceBox image_region(const FaceBox& b);
// Whether the landmarks form a face: eyes apart and level with each other in the face's own frame,
// the nose between and below them, the mouth below the nose, all inside the box. True without
// landmarks (nothing to check).
bool plausible_landmarks(const FaceBox& b);

// The ideal camera: projects the simulated person's head through the pinhole model, from the
// robot pose and tilt at the capture time. Optional Gaussian pixel noise with a fixed seed.
class SimProjectionSource : public ObservationSource {
 public:
  SimProjectionSource(const CameraModel& camera, const model::RobotGeometry& geometry, const PersonConfig& person,
                      double pixel_noise, std::uint64_t seed);
  FaceMeasurement observe(std::int64_t stamp_ns, const model::RobotPose& pose) override;
  bool needs_pose() const override { return true; }
  PersonSample person(std::int64_t stamp_ns) const;

 private:
  CameraModel camera_;
  model::RobotGeometry geometry_;
  PersonConfig person_;
  double pixel_noise_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_{0.0, 1.0};
};

}  // namespace facetrack::camera_face_detector

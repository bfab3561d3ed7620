// Follows one person's face between detections, so the detector can run at frame rate on a slow
// PC and the robot keeps the person it has.
//
// Inputs:  frames, with their time (s).
// Outputs: the tracked box (px, smoothed), whether it was measured this frame, its confidence,
//          a track id that changes only when a new person is picked, and the faces seen.
//
// Each frame either searches the whole frame (every redetect_every frames, and after any frame
// that missed the face) or a region roi_scale times the predicted box, resized up to the ROI detector's input, so
// small faces become big enough for it. A constant-velocity Kalman filter on (cx, cy, w) smooths
// the box: white-acceleration process noise q (px²/s³) and measurement noise r (px) per coordinate.
// Identity is sticky: while the track is found, a bigger face elsewhere never replaces it; only
// after it has been missing for stickiness s may a new face be picked. The first pick weighs
// confidence and plausibility (size not more than max_width_fraction of the frame), or takes the
// largest or the most central face.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

#include "facetrack/camera_face_detector/frame.h"

namespace facetrack::camera_face_detector {

enum class FirstPick { Confident, Largest, Central };

struct TrackerConfig {
  int redetect_every = 15;           // frames between full-frame searches
  double roi_scale = 2.5;            // search region, times the predicted box
  double stickiness = 0.15;          // s a lost track is kept before another face may be picked
  double max_width_fraction = 0.45;  // a "face" wider than this share of the frame is implausible
  double min_confidence = 0.5;
  FirstPick first_pick = FirstPick::Confident;
  double process_noise = 2000.0;     // px²/s³
  double measurement_noise = 2.0;    // px
};

struct TrackResult {
  bool tracking = false;   // a track exists (measured now, or coasting within stickiness)
  bool measured = false;   // the face was found this frame
  FaceBox box;             // smoothed
  std::int32_t track_id = -1;
  std::uint32_t face_count = 0;
  bool full_frame = false; // this frame searched the whole image
};

// The first of two detectors that finds anything: BlazeFace's front model for most frames, and
// its back model, better at small faces, only when the front one finds none.
class FirstOfDetector : public FaceDetector {
 public:
  FirstOfDetector(FaceDetector& first, FaceDetector& second) : first_(first), second_(second) {}
  void detect(const cv::Mat& image, std::vector<FaceBox>& faces) override {
    first_.detect(image, faces);
    if (faces.empty()) second_.detect(image, faces);
  }
  std::string name() const override { return first_.name() + "+" + second_.name(); }

 private:
  FaceDetector& first_;
  FaceDetector& second_;
};

class FaceTracker {
 public:
  // `full` searches whole frames, `roi` searches crops (may be the same detector).
  FaceTracker(const TrackerConfig& config, FaceDetector& full, FaceDetector& roi);
  TrackResult update(const cv::Mat& frame, double t);

 private:
  int pick(const std::vector<FaceBox>& faces, const cv::Size& frame) const;
  int match(const std::vector<FaceBox>& faces) const;
  void predict(double t);
  void correct(const FaceBox& b);
  FaceBox box() const;

  TrackerConfig config_;
  FaceDetector& full_;
  FaceDetector& roi_;
  bool has_track_ = false;
  std::int32_t next_id_ = 1, id_ = -1;
  double t_ = 0.0, last_seen_ = 0.0;
  std::uint32_t frame_ = 0, face_count_ = 0;
  bool missed_ = false;
  double aspect_ = 1.0;
  Eigen::Matrix<double, 6, 1> x_ = Eigen::Matrix<double, 6, 1>::Zero();  // cx, cy, w, and rates
  Eigen::Matrix<double, 6, 6> p_ = Eigen::Matrix<double, 6, 6>::Identity();
  std::vector<FaceBox> faces_;
  cv::Mat crop_;
};

}  // namespace facetrack::camera_face_detector

// Follows one person's face between detections, so the participant runs at frame rate on a slow
// PC and the robot keeps the person it has.
//
// Inputs:  frames (BGR8), with their capture time (s).
// Outputs: the tracked box (px, smoothed), whether it was measured this frame and how (detector or
//          optical flow), its confidence, a track id that changes only when a new person is
//          picked, and the number of faces seen in the last full-frame search.
//
// Three kinds of frame, cheapest first:
// - flow: the box is carried from the previous frame by pyramidal Lucas-Kanade optical flow on a
//   grid of points inside it, checked forward and backward (the forward-backward error rejects
//   points that slid off the face); the median displacement moves it and the median ratio of
//   point-pair distances scales it. About 0.4 ms at 320x240, where one BlazeFace call costs
//   2.5-4 ms (docs/performance.md).
// - ROI search: the detector on a region roi_scale times the predicted box, resized up to the
//   ROI detector's input so a small face fills it; when flow fails, and on the frame after a
//   full-frame search found the face, since a small face's box from a whole frame is coarse.
// - full frame: every redetect_every frames, with no track, and after a frame with no
//   measurement; this also counts the faces in view. It is the detector's coarse() pass.
// A new track needs evidence: the face a full frame picks is looked at again on the next frame
// (the detector's confirm(): for BlazeFace, an upright crop whose landmarks must form a face), and
// only then does the track start. A cat, a cup or a badge never becomes the person.
// No frame runs the network more than once (the back model aside, when the front one finds no
// face at all in a full frame).
// A detection always wins over flow, so flow drift lasts at most redetect_every frames; a track
// the detector cannot find is carried by flow alone for stickiness s at most.
//
// A constant-velocity Kalman filter on (cx, cy, w) smooths the box: white-acceleration process
// noise q (px²/s³) and measurement noise r (px) per coordinate, for detector and flow alike.
// Identity is sticky: while the track is found, a bigger face elsewhere never replaces it; only
// after it has been missing for stickiness s may a new face be picked. The first pick weighs
// confidence and plausibility (size not more than max_width_fraction of the frame), or takes the
// largest or the most central face.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "facetrack/camera_face_detector/frame.h"
#include "facetrack/runtime/config_schema.h"

namespace facetrack::camera_face_detector {

enum class FirstPick { Confident, Largest, Central };

struct TrackerConfig {
  int redetect_every = 150;          // frames between full-frame searches (5 s at 30 fps)
  bool flow = true;                  // false: the ROI detector on every frame between full searches
  double roi_scale = 2.5;            // search region, times the predicted box
  double stickiness = 0.15;          // s a lost track is kept before another face may be picked
  double max_width_fraction = 0.45;  // a "face" wider than this share of the frame is implausible
  double min_confidence = 0.5;
  FirstPick first_pick = FirstPick::Confident;
  double process_noise = 2000.0;   // px²/s³
  double measurement_noise = 2.0;  // px
  double flow_face_width = 40.0;   // px: larger faces are tracked on a scaled-down crop
  double flow_max_error = 1.0;     // px (at flow scale): median forward-backward error allowed
};

inline void declare(config::Fields& f, TrackerConfig& c) {
  f.field("redetect_every", c.redetect_every, "frames", config::in_range(1, 1000),
          "between full-frame searches (150: 5 s at 30 fps)");
  f.field("flow", c.flow, "", {},
          "optical flow carries the face between detections; false: the detector searches around it every frame");
  f.field("roi_scale", c.roi_scale, "", config::in_range(1.0, 10.0), "search region around the face, times its box");
  f.field("stickiness", c.stickiness, "s", config::non_negative(),
          "a lost person is kept this long before another face may be picked");
  f.option("first_pick", c.first_pick,
           {{"confident", FirstPick::Confident}, {"largest", FirstPick::Largest}, {"central", FirstPick::Central}},
           "which face a new track starts on");
  f.field("min_confidence", c.min_confidence, "", config::in_range(0.0, 1.0), "detections below this are ignored");
  f.field("process_noise", c.process_noise, "px²/s³", config::positive(), "white acceleration of the box filter");
  f.field("measurement_noise", c.measurement_noise, "px", config::positive(), "per box coordinate");
  f.field("flow_face_width", c.flow_face_width, "px", config::in_range(16.0, 400.0),
          "larger faces are tracked on a scaled-down crop");
  f.field("flow_max_error", c.flow_max_error, "px", config::positive(), "median forward-backward flow error allowed");
}

enum class Measured { None, Detector, Flow };

struct TrackResult {
  bool tracking = false;  // a track exists (measured now, or coasting within stickiness)
  bool measured = false;  // the face was found this frame
  Measured by = Measured::None;
  FaceBox box;  // smoothed
  std::int32_t track_id = -1;
  std::uint32_t face_count = 0;
  bool full_frame = false;  // this frame searched the whole image
  bool detector_ran = false;
};

class FaceTracker {
 public:
  // `full` searches whole frames and confirms picks, `roi` searches crops (may be the same).
  FaceTracker(const TrackerConfig& config, FaceDetector& full, FaceDetector& roi);
  TrackResult update(const cv::Mat& frame, double t);

 private:
  int pick(const std::vector<FaceBox>& faces, const cv::Size& frame, double t) const;
  int match(const std::vector<FaceBox>& faces, const FaceBox& predicted) const;
  cv::Rect region(const FaceBox& b, const cv::Size& frame) const;  // roi_scale times b, in the frame
  void search_roi(const cv::Mat& frame, const FaceBox& around);
  bool flow(const cv::Mat& frame, FaceBox& moved);
  void keep_for_flow(const cv::Mat& frame, const FaceBox& b);
  void predict(double t);
  void correct(const FaceBox& b);
  FaceBox box() const;
  // The frame after a pick: the candidate's second look, and the track's start if it is a face.
  TrackResult start_on_candidate(const cv::Mat& frame, double t);

  TrackerConfig config_;
  FaceDetector& full_;
  FaceDetector& roi_;
  bool has_track_ = false;
  bool has_candidate_ = false;  // a pick waiting for its second look
  FaceBox candidate_;
  // Picks the second look refused (s), passed over for a second: a cat that BlazeFace likes
  // better than the person must not hide the person.
  struct Refused {
    FaceBox box;
    double t = -1.0;
    bool recent(double now) const;  // refused within the last second
  };
  std::array<Refused, 4> refused_{};
  std::size_t refused_next_ = 0;
  std::int32_t next_id_ = 1, id_ = -1;
  double t_ = 0.0, last_seen_ = 0.0, confidence_ = 0.0;
  double unconfirmed_since_ = -1.0;  // s: when the detector first failed to find the track
  std::uint32_t frame_ = 0, face_count_ = 0, since_full_ = 0;
  bool missed_ = false, refine_ = false;
  double aspect_ = 1.0;
  Eigen::Matrix<double, 6, 1> x_ = Eigen::Matrix<double, 6, 1>::Zero();  // cx, cy, w, and rates
  Eigen::Matrix<double, 6, 6> p_ = Eigen::Matrix<double, 6, 6>::Identity();
  std::vector<FaceBox> faces_;
  cv::Mat crop_;
  // Flow state: the previous frame's grey crop (as an image pyramid), where it came from, and the
  // raw box in it.
  bool flow_ready_ = false;
  cv::Rect flow_roi_;
  double flow_scale_ = 1.0;
  FaceBox flow_box_;
  cv::Mat grey_, small_;
  std::vector<cv::Mat> prev_pyramid_, pyramid_;
  std::vector<cv::Point2f> points_, forward_, backward_;
  std::vector<unsigned char> status_, status_back_;
  std::vector<float> errors_, values_;
};

}  // namespace facetrack::camera_face_detector

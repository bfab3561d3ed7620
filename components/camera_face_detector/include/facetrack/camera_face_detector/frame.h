// Seams for the real camera pipeline: a frame source yields timestamped images, a detector finds
// faces in one. Real capture and detection (V4L2, video files, cascades, BlazeFace) plug in here;
// an ObservationSource then turns their boxes into FaceMeasurements.
//
// Inputs:  images (OpenCV Mat, BGR8).   Outputs: FaceBox lists in pixel coordinates.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "facetrack/camera_face_detector/source.h"

namespace facetrack::camera_face_detector {

// The largest frame, in px on either side, that a file source takes.
constexpr int kMaxFrameSide = 8192;

struct Frame {
  std::int64_t stamp_ns = 0;  // capture time
  std::uint32_t seq = 0;
  cv::Mat image;
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // False at the end of the stream or on a capture failure (see describe()).
  virtual bool next(Frame& frame) = 0;
  virtual std::string describe() const = 0;
};

class FaceDetector {
 public:
  virtual ~FaceDetector() = default;
  // Replaces `faces` with the faces found in `image`.
  virtual void detect(const cv::Mat& image, std::vector<FaceBox>& faces) = 0;
  // A whole frame's candidates for a new track, at the least cost, or `thorough`ly (every model:
  // the cheap pass's best candidates were refused); by default detect().
  virtual void coarse(const cv::Mat& image, std::vector<FaceBox>& faces, bool thorough) {
    (void)thorough;
    detect(image, faces);
  }
  // A second look at a candidate before a track starts on it (true: a face, and where); by
  // default the candidate is believed.
  virtual bool confirm(const cv::Mat& image, const FaceBox& candidate, FaceBox& face) {
    (void)image;
    face = candidate;
    return true;
  }
  virtual std::string name() const = 0;
};

}  // namespace facetrack::camera_face_detector

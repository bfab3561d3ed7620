// Face detection with OpenCV's frontal-face cascades (Haar or LBP), as shipped by Debian's
// opencv-data, and frame sources for images, image sequences and videos.
//
// Inputs:  BGR frames.   Outputs: FaceBox lists in pixels (rows down), confidence from the
//          cascade's level weights, squashed to 0..1.
// Errors:  DetectorError / FrameError, one line naming the path and what was expected.
#pragma once

#include <opencv2/objdetect.hpp>
#include <opencv2/videoio.hpp>

#include <stdexcept>
#include <string>
#include <vector>

#include "facetrack/camera_face_detector/frame.h"

namespace facetrack::camera_face_detector {

class DetectorError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
class FrameError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A still image as BGR8 (gray and BGRA files come as BGR). FrameError "<path>: not a readable
// image (<what>)" when OpenCV cannot read it, and also when it refuses the file's header (one that
// claims more pixels than it will allocate): one line naming the file, never OpenCV's assertion.
cv::Mat read_image(const std::string& path, const std::string& what = "");

// The installed cascade for "haar" or "lbp", or the override when not empty.
std::string cascade_path(const std::string& kind, const std::string& override_path);

class CascadeDetector : public FaceDetector {
 public:
  // kind: haar | lbp. Throws DetectorError when the file is missing or not a cascade.
  CascadeDetector(const std::string& kind, const std::string& override_path = "");
  void detect(const cv::Mat& image, std::vector<FaceBox>& faces) override;
  std::string name() const override { return kind_; }

 private:
  std::string kind_;
  cv::CascadeClassifier cascade_;
  cv::Mat gray_;
};

// An image (looped), a folder-free sequence "a.png,b.png", or a video file. Throws FrameError
// naming the path when it cannot be read.
class FileSource : public FrameSource {
 public:
  explicit FileSource(const std::string& path, bool loop_images = true);
  bool next(Frame& frame) override;
  std::string describe() const override { return path_; }

 private:
  std::string path_;
  std::vector<cv::Mat> images_;
  cv::VideoCapture video_;
  bool loop_;
  std::size_t index_ = 0;
  std::uint32_t seq_ = 0;
};

double iou(const FaceBox& a, const FaceBox& b);

}  // namespace facetrack::camera_face_detector

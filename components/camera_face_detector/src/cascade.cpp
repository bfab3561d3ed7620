#include "facetrack/camera_face_detector/cascade.h"
#include "facetrack/camera_face_detector/detector.h"

#include <fcntl.h>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <sstream>

namespace facetrack::camera_face_detector {

namespace {

// OpenCV and its video backends (FFmpeg, GStreamer) print their own complaints on stderr when a
// file is not an image or video they read; the refusal is ours, in one line. While a file is
// opened and probed, stderr goes nowhere (one opening at a time: the descriptor is the process's).
class QuietStderr {
 public:
  QuietStderr() : lock_(mutex()) {
    std::fflush(stderr);
    saved_ = ::fcntl(STDERR_FILENO, F_DUPFD_CLOEXEC, 0);  // not into what a backend starts meanwhile
    const int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (saved_ >= 0 && null >= 0) ::dup2(null, STDERR_FILENO);
    if (null >= 0) ::close(null);
  }
  ~QuietStderr() {
    std::fflush(stderr);
    if (saved_ >= 0) {
      ::dup2(saved_, STDERR_FILENO);
      ::close(saved_);
    }
  }
  QuietStderr(const QuietStderr&) = delete;
  QuietStderr& operator=(const QuietStderr&) = delete;

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  std::lock_guard<std::mutex> lock_;
  int saved_ = -1;
};

}  // namespace

cv::Mat read_image(const std::string& path, const std::string& what) {
  const std::string why = what.empty() ? "" : " (" + what + ")";
  cv::Mat img;
  try {
    const QuietStderr quiet;  // OpenCV's warning would be a second line
    img = cv::imread(path, cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    // OpenCV's text of the rule its header broke, on one line.
    std::string rule = e.err;
    std::replace(rule.begin(), rule.end(), '\n', ' ');
    throw FrameError(path + ": not a readable image" + why + ": OpenCV refuses its header (" + rule + ")");
  }
  if (img.empty()) throw FrameError(path + ": not a readable image" + why);
  return img;
}

std::string cascade_path(const std::string& kind, const std::string& override_path) {
  if (!override_path.empty()) return override_path;
  const std::string file = kind == "lbp" ? "lbpcascades/lbpcascade_frontalface_improved.xml"
                                         : "haarcascades/haarcascade_frontalface_default.xml";
  for (const char* root : {"/usr/share/opencv4", "/usr/local/share/opencv4", "/usr/share/opencv"}) {
    const std::string p = std::string(root) + "/" + file;
    if (std::filesystem::is_regular_file(p)) return p;
  }
  return std::string("/usr/share/opencv4/") + file;  // named in the error below
}

CascadeDetector::CascadeDetector(const std::string& kind, const std::string& override_path) : kind_(kind) {
  if (kind != "haar" && kind != "lbp") throw DetectorError("unknown cascade '" + kind + "' (haar, lbp)");
  const std::string path = cascade_path(kind, override_path);
  if (!std::filesystem::is_regular_file(path))
    throw DetectorError(path + ": " + kind + " cascade not found (apt-get install opencv-data, or set cascade)");
  bool ok = false;
  try {
    ok = cascade_.load(path);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok || cascade_.empty()) throw DetectorError(path + ": not an OpenCV " + kind + " cascade");
}

void CascadeDetector::detect(const cv::Mat& image, std::vector<FaceBox>& faces) {
  faces.clear();
  if (image.empty()) return;
  if (image.channels() == 3)
    cv::cvtColor(image, gray_, cv::COLOR_BGR2GRAY);
  else if (image.channels() == 1)
    gray_ = image;
  else
    return;
  cv::equalizeHist(gray_, gray_);
  std::vector<cv::Rect> rects;
  std::vector<int> levels;
  std::vector<double> weights;
  const int min_side = std::max(12, std::min(gray_.cols, gray_.rows) / 20);
  cascade_.detectMultiScale(gray_, rects, levels, weights, 1.1, 4, 0, cv::Size(min_side, min_side), cv::Size(), true);
  for (std::size_t i = 0; i < rects.size(); ++i) {
    const double w = i < weights.size() ? weights[i] : 1.0;
    faces.push_back({static_cast<double>(rects[i].x), static_cast<double>(rects[i].y),
                     static_cast<double>(rects[i].width), static_cast<double>(rects[i].height),
                     1.0 / (1.0 + std::exp(-w))});
  }
}

namespace {
// Beyond this a frame is refused, not detected in: nothing sees a face in so many pixels at once
// (the network takes 128 or 256 px), and a frame of a wrong header can claim gigabytes.
void check_size(const std::string& path, const cv::Mat& image) {
  if (image.cols > kMaxFrameSide || image.rows > kMaxFrameSide)
    throw FrameError(path + ": " + std::to_string(image.cols) + "x" + std::to_string(image.rows) + " px, larger than " +
                     std::to_string(kMaxFrameSide) + " px on a side (scale it down first)");
}
}  // namespace

FileSource::FileSource(const std::string& path, bool loop_images) : path_(path), loop_(loop_images) {
  std::vector<std::string> parts;
  std::stringstream ss(path);
  for (std::string p; std::getline(ss, p, ',');) parts.push_back(p);
  const std::string first = parts.empty() ? path : parts.front();
  if (!std::filesystem::exists(first)) throw FrameError(first + ": no such file");
  const std::string ext = std::filesystem::path(first).extension().string();
  const bool video = ext == ".avi" || ext == ".mp4" || ext == ".mkv" || ext == ".mov" || ext == ".webm";
  if (video) {
    cv::Mat probe;
    bool opened = false, read = false;
    {
      const QuietStderr quiet;
      opened = video_.open(first) && video_.isOpened();
      read = opened && video_.read(probe) && !probe.empty();
    }
    if (!opened) throw FrameError(first + ": cannot open as video");
    if (!read) throw FrameError(first + ": no readable frame (corrupt video?)");
    check_size(first, probe);
    video_.set(cv::CAP_PROP_POS_FRAMES, 0);
    return;
  }
  for (const auto& p : parts) {
    cv::Mat img = read_image(p);
    check_size(p, img);
    images_.push_back(img);
  }
}

bool FileSource::next(Frame& frame) {
  frame.stamp_ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
  frame.seq = seq_++;
  if (video_.isOpened()) return video_.read(frame.image) && !frame.image.empty();
  if (images_.empty() || (!loop_ && index_ >= images_.size())) return false;
  frame.image = images_[index_ % images_.size()];
  ++index_;
  return true;
}

double iou(const FaceBox& a, const FaceBox& b) {
  const double x0 = std::max(a.left, b.left), y0 = std::max(a.top, b.top);
  const double x1 = std::min(a.left + a.width, b.left + b.width), y1 = std::min(a.top + a.height, b.top + b.height);
  const double inter = std::max(0.0, x1 - x0) * std::max(0.0, y1 - y0);
  const double uni = a.width * a.height + b.width * b.height - inter;
  return uni > 0.0 ? inter / uni : 0.0;
}

namespace {

Detectors make_cascade(const DetectorConfig& c) {
  Detectors d;
  d.full = std::make_unique<CascadeDetector>(c.kind, c.cascade);
  d.roi = d.full.get();
  return d;
}

const DetectorRegistry::Registrar haar("haar", "OpenCV's frontal-face Haar cascade", make_cascade);
const DetectorRegistry::Registrar lbp("lbp", "OpenCV's frontal-face LBP cascade", make_cascade);

}  // namespace

}  // namespace facetrack::camera_face_detector

#include "facetrack/camera_face_detector/camera_config.h"

#include <opencv2/core/persistence.hpp>
#include <opencv2/core/utils/logger.hpp>

#include <cmath>
#include <filesystem>
#include <stdexcept>

namespace facetrack::camera_face_detector {

using config::in_range;
using config::non_negative;
using config::positive;

std::uint32_t CameraConfig::delay_frames() const { return static_cast<std::uint32_t>(std::llround(delay * rate)); }

namespace {

// f_x, f_y, c_x, c_y (and the image size, when present) from an OpenCV calibration file, such as
// the one calibrateCamera's sample writes: camera_matrix is the 3x3 K.
void read_calibration(config::Fields& f, const std::string& path, CameraModel& c) {
  cv::FileStorage fs;
  if (std::filesystem::is_regular_file(path)) {
    // OpenCV logs its own parse errors; the one-line error below is ours.
    const auto level = cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    try {
      fs.open(path, cv::FileStorage::READ);
    } catch (const cv::Exception&) {
    }
    cv::utils::logging::setLogLevel(level);
  }
  if (!fs.isOpened()) f.fail("calibration", "cannot read the OpenCV calibration file " + path);
  cv::Mat k;
  fs["camera_matrix"] >> k;
  if (k.rows != 3 || k.cols != 3) f.fail("calibration", path + " has no 3x3 camera_matrix");
  k.convertTo(k, CV_64F);
  if (!(k.at<double>(0, 0) > 0 && k.at<double>(1, 1) > 0))
    f.fail("calibration", path + ": camera_matrix needs f_x, f_y > 0");
  int w = 0, h = 0;
  if (!fs["image_width"].empty()) fs["image_width"] >> w;
  if (!fs["image_height"].empty()) fs["image_height"] >> h;
  if (w > 0 && h > 0) c.width = w, c.height = h;
  c.intrinsics.fx = k.at<double>(0, 0);
  c.intrinsics.fy = k.at<double>(1, 1);
  c.cx = k.at<double>(0, 2);
  c.cy = k.at<double>(1, 2);
}

}  // namespace

void apply_calibration(config::Fields& f, CameraModel& c) {
  std::filesystem::path p = c.calibration;
  if (p.is_relative()) p = std::filesystem::path(f.file_of("calibration")).parent_path() / p;
  c.calibration = std::filesystem::absolute(p).lexically_normal().string();
  read_calibration(f, c.calibration, c);
  // The calibration file decides; the same values in the config as well would be ambiguous.
  for (const char* key : {"fx", "fy", "cx", "cy", "width", "height"}) {
    if (f.present(key)) f.fail(key, "is set by the calibration file " + c.calibration + "; remove it");
    double unset = 0.0;
    f.field(key, unset, "", {}, "");  // null (unset by an extends: file) is read as absent
  }
}

const std::vector<std::string>& source_names() {
  static const std::vector<std::string> names{"sim", "render", "camera", "video", "image"};
  return names;
}

std::unique_ptr<ObservationSource> make_source(const CameraConfig& c, bool lockstep) {
  if (c.source == "sim")
    return std::make_unique<SimProjectionSource>(c.camera, c.geometry, c.person, c.pixel_noise, c.seed);
  if (c.source == "render") {
    RenderConfig r = c.render;
    r.background = c.detector.in_data_dir(r.background);
    r.face = c.detector.in_data_dir(r.face);
    r.companion = c.detector.in_data_dir(r.companion);
    return std::make_unique<RenderSource>(c.camera, c.geometry, c.person, r, c.detector);
  }
  if (lockstep) throw std::runtime_error("camera_face_detector: source " + c.source + " runs in real time");
  return std::make_unique<CaptureSource>(c.source, c.input, c.camera, c.rate, c.detector);
}

}  // namespace facetrack::camera_face_detector

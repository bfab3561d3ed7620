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

void declare(config::Fields& f, CameraModel& c) {
  f.field("calibration", c.calibration, "", {},
          "an OpenCV calibration file (camera_matrix, image_width/height): it then sets fx, fy, cx, cy, "
          "width and height, which must be unset (null)");
  if (!c.calibration.empty()) {
    if (!f.reading()) return;  // the file sets the rest, as it will when this is read back
    std::filesystem::path p = c.calibration;
    if (p.is_relative()) p = std::filesystem::path(f.file_of("calibration")).parent_path() / p;
    c.calibration = p.lexically_normal().string();
    read_calibration(f, c.calibration, c);
    // The calibration file decides; the same values in the config as well would be ambiguous.
    for (const char* key : {"fx", "fy", "cx", "cy", "width", "height"}) {
      if (f.present(key)) f.fail(key, "is set by the calibration file " + c.calibration + "; remove it");
      double unset = 0.0;
      f.field(key, unset, "", {}, "");  // null (unset by an extends: file) is read as absent
    }
    f.field("face_width", c.intrinsics.face_width, "m", positive(), "F: the user's face width (Table I)");
    return;
  }
  f.field("width", c.width, "px", positive(), "");
  f.field("height", c.height, "px", positive(), "");
  f.field("fx", c.intrinsics.fx, "px", positive(), "Table I");
  f.field("fy", c.intrinsics.fy, "px", positive(), "Table I");
  if (f.reading()) c.cx = c.width / 2.0, c.cy = c.height / 2.0;  // the default: the image centre
  f.field("cx", c.cx, "px", in_range(0.0, c.width), "principal point column (default: width / 2)");
  f.field("cy", c.cy, "px", in_range(0.0, c.height), "principal point row (default: height / 2)");
  f.field("face_width", c.intrinsics.face_width, "m", positive(), "F: the user's face width (Table I)");
}

void declare(config::Fields& f, RenderConfig& c) {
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
  f.field("face_box_left_top_width", box, "px", non_negative(), "the face in the face photo");
  c.face_left = box.x(), c.face_top = box.y(), c.face_width = box.z();
  f.field("face_box_height", c.face_height, "px", positive(), "");
  f.field("noise", c.noise, "", non_negative(), "Gaussian pixel noise, std on the 0-255 scale");
  f.field("blur", c.blur, "px", non_negative(), "Gaussian blur sigma");
  f.field("brightness", c.brightness, "", in_range(0.05, 4.0), "gain on every pixel (0.5: a dim room)");
}

void declare(config::Fields& f, PersonConfig& c) {
  f.option("motion", c.motion,
           {{"static", PersonMotion::Static}, {"circle", PersonMotion::Circle}, {"waypoints", PersonMotion::Waypoints}},
           "static | circle (the paper's scenario (19)) | waypoints");
  std::vector<std::vector<double>> rows;
  for (const auto& w : c.waypoints) rows.push_back({w.t, w.x, w.y, w.z});
  f.rows(config::Key{"waypoints", "s, m, m, m", {}, "[t, x, y, z] rows, times increasing"}, rows, 4);
  if (f.reading()) {
    c.waypoints.clear();
    for (const auto& row : rows) {
      if (!c.waypoints.empty() && !(row[0] > c.waypoints.back().t)) f.fail("waypoints", "times must increase");
      c.waypoints.push_back({row[0], row[1], row[2], row[3]});
    }
    if (c.motion == PersonMotion::Waypoints && c.waypoints.empty())
      f.fail("waypoints", "motion waypoints needs at least one waypoint [t, x, y, z]");
  }
  f.field("start", c.start, "m", {}, "x (left), y (height), z (ahead) in the world frame");
  f.field("speed", c.speed, "m/s", non_negative(), "circle only (10 cm/s in (19))");
  f.field("turn_per_step", c.turn_per_step, "rad", in_range(-M_PI, M_PI), "per step, circle only (5° in (19))");
  f.field("step_period", c.step_period, "s", positive(), "per step of (19), circle only");
}

void declare(config::Fields& f, CameraConfig& c) {
  f.one_of("source", c.source, source_names(),
           "sim: ideal pinhole projection of the simulated person | render: real photos drawn from the "
           "simulated poses | camera: a V4L2 webcam | video, image: files");
  if (f.reading() && c.source == "camera" && c.input.empty()) c.input = "0";
  f.field("input", c.input, "", {}, "camera: device index or path | video, image: the file(s)");
  if (f.reading() && (c.source == "video" || c.source == "image") && c.input.empty())
    f.fail("input", "source " + c.source + " needs input: the file to read");
  f.section("detector", c.detector, "for the render, camera, video and image sources");
  f.section("render", c.render, "source render only");
  f.field("view", c.view, "", {}, "a window with the overlay (needs a display; --view)");
  f.field("record_video", c.record_video, "", {}, "write the overlay to this .avi (--record-video)");
  f.field("rate", c.rate, "Hz", in_range(1.0, 1000.0), "the camera rate; also the lockstep step");
  f.field("pixel_noise", c.pixel_noise, "px", non_negative(), "std of Gaussian noise on x_i, y_i, d_x (sim)");
  f.field("seed", c.seed, "", non_negative(), "of the sim source's noise");
  f.section("person", c.person, "the simulated person (sim and render)");
  f.field("delay", c.delay, "s", in_range(0.0, 2.0), "from capture to delivery (lockstep, rounded to whole frames)");
  f.field("occlusion_start", c.occlusion_start, "s", {},
          "the face is hidden from here for occlusion_duration (< 0: never)");
  f.field("occlusion_duration", c.occlusion_duration, "s", non_negative(), "");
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
    return std::make_unique<RenderSource>(c.camera, c.geometry, c.person, r, c.detector);
  }
  if (lockstep) throw std::runtime_error("camera_face_detector: source " + c.source + " runs in real time");
  return std::make_unique<CaptureSource>(c.source, c.input, c.camera, c.rate, c.detector);
}

}  // namespace facetrack::camera_face_detector

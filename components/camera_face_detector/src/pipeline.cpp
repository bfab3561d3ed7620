#include "facetrack/camera_face_detector/pipeline.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <filesystem>

namespace facetrack::camera_face_detector {

FramePipeline::FramePipeline(const DetectorConfig& config, const CameraModel& camera)
    : camera_(camera), detectors_(DetectorRegistry::instance().make(config)) {
  tracker_ = std::make_unique<FaceTracker>(config.tracker, *detectors_.full, *detectors_.roi);
}

FaceMeasurement FramePipeline::process(const cv::Mat& input, double t) {
  FaceMeasurement m;
  const bool convert = input.type() == CV_8UC1 || input.type() == CV_8UC4;
  if (convert && !input.empty())
    cv::cvtColor(input, converted_, input.channels() == 1 ? cv::COLOR_GRAY2BGR : cv::COLOR_BGRA2BGR);
  const cv::Mat& frame = convert ? converted_ : input;
  if (input.empty() || frame.type() != CV_8UC3 || frame.cols != camera_.width || frame.rows != camera_.height) {
    ++skipped_;
    if (input.empty())
      skip_reason_ = "empty frame";
    else if (frame.type() != CV_8UC3)
      skip_reason_ = std::to_string(input.channels()) + "-channel frame of " + std::to_string(input.elemSize1() * 8) +
                     "-bit samples; the camera takes 8-bit grey, BGR or BGRA";
    else
      skip_reason_ = std::to_string(frame.cols) + "x" + std::to_string(frame.rows) + " frame; the camera is " +
                     std::to_string(camera_.width) + "x" + std::to_string(camera_.height);
    return m;
  }
  const TrackResult r = tracker_->update(frame, t);
  m.face_count = r.face_count;
  if (!r.measured) return m;
  const FaceBox& b = r.box;
  m.detected = true;
  m.x_i = image_state_from_box(camera_, b.left, b.top, b.width, b.height);
  m.left = b.left, m.top = b.top, m.width = b.width, m.height = b.height;
  m.confidence = b.confidence;
  m.track_id = r.track_id;
  return m;
}

CaptureSource::CaptureSource(const std::string& kind, const std::string& input, const CameraModel& camera, double fps,
                             const DetectorConfig& detector)
    : kind_(kind), input_(input), camera_(camera), fps_(fps), pipeline_(detector, camera) {
  // Files must be readable at start (a bad path is a config mistake); a camera may come later.
  if (kind_ != "camera")
    file_ = std::make_unique<FileSource>(input_, kind_ == "image");
  else
    open();
}

bool CaptureSource::open() {
  const bool index = !input_.empty() && input_.find_first_not_of("0123456789") == std::string::npos;
  const bool ok = index ? capture_.open(std::stoi(input_), cv::CAP_V4L2) : capture_.open(input_, cv::CAP_V4L2);
  if (!ok || !capture_.isOpened()) {
    error_ = "camera " + input_ + ": cannot open (missing, or busy in another program)";
    return false;
  }
  capture_.set(cv::CAP_PROP_FRAME_WIDTH, camera_.width);
  capture_.set(cv::CAP_PROP_FRAME_HEIGHT, camera_.height);
  capture_.set(cv::CAP_PROP_FPS, fps_);
  error_.clear();
  return true;
}

FaceMeasurement CaptureSource::observe(std::int64_t stamp_ns, const model::RobotPose&) {
  const double t = static_cast<double>(stamp_ns) * 1e-9;
  if (file_) {
    Frame f;
    if (!file_->next(f)) {
      error_ = input_ + ": end of input";
      return {};
    }
    frame_ = f.image;
    return pipeline_.process(f.image, t);
  }
  if (!capture_.isOpened()) {
    if (t - last_attempt_ >= 1.0) {
      last_attempt_ = t;
      open();
    }
    return {};
  }
  if (!capture_.read(frame_) || frame_.empty()) {
    capture_.release();
    error_ = "camera " + input_ + ": no frame (unplugged?)";
    return {};
  }
  return pipeline_.process(frame_, t);
}

void draw_overlay(cv::Mat& frame, const CameraModel& camera, const Eigen::Vector3d& desired, const Overlay& o) {
  const cv::Point2d want(camera.cx + desired.x(), camera.cy - desired.y());
  const double dw = desired.z();
  cv::rectangle(frame, cv::Rect2d(want.x - dw / 2, want.y - dw / 2, dw, dw), cv::Scalar(255, 128, 0), 1);
  if (o.detected) {
    const cv::Rect2d b(o.box.left, o.box.top, o.box.width, o.box.height);
    cv::rectangle(frame, b, cv::Scalar(0, 255, 0), 2);
    const cv::Point2d c(b.x + b.width / 2, b.y + b.width / 2);
    cv::arrowedLine(frame, c, want, cv::Scalar(0, 255, 255), 1, cv::LINE_AA, 0, 0.15);
  }
  char text[160];
  std::snprintf(text, sizeof text, "SI %.0f  %s", o.si, o.mode.c_str());
  cv::putText(frame, text, {4, 14}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  std::snprintf(text, sizeof text, "v %+.3f  w %+.3f  wt %+.3f", o.v, o.w, o.w_t);
  cv::putText(frame, text, {4, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
}

RenderSource::RenderSource(const CameraModel& camera, const model::RobotGeometry& geometry, const PersonConfig& person,
                           const RenderConfig& render, const DetectorConfig& detector)
    : camera_(camera),
      geometry_(geometry),
      person_(person),
      config_(render),
      pipeline_(detector, camera),
      rng_(render.seed) {
  cv::Mat bg = read_image(render.background, "render background");
  const auto& r = render.background_crop;
  if (r[2] > 0 && r[3] > 0) {
    const cv::Rect crop(r[0], r[1], r[2], r[3]);
    if ((crop & cv::Rect(0, 0, bg.cols, bg.rows)) != crop)
      throw FrameError(render.background + ": background_crop lies outside the " + std::to_string(bg.cols) + "x" +
                       std::to_string(bg.rows) + " image");
    bg = bg(crop);
  }
  cv::resize(bg, background_, cv::Size(camera.width, camera.height));
  cv::Mat face = read_image(render.face, "render face");
  // The billboard shows the face with a margin; it is sized so the face box itself is F wide.
  const double margin = 0.35;
  cv::Rect crop(static_cast<int>(render.face_left - margin * render.face_width),
                static_cast<int>(render.face_top - margin * render.face_height),
                static_cast<int>(render.face_width * (1 + 2 * margin)),
                static_cast<int>(render.face_height * (1 + 2 * margin)));
  crop &= cv::Rect(0, 0, face.cols, face.rows);
  face_ = face(crop).clone();
  if (!render.companion.empty()) {
    companion_ = read_image(render.companion, "render companion");
  }
  const double m_per_px = camera.intrinsics.face_width / render.face_width;
  extent_w_ = crop.width * m_per_px;
  extent_h_ = crop.height * m_per_px;
}

void RenderSource::draw_billboard(const cv::Mat& photo, const Eigen::Vector3d& centre, double heading, double w,
                                  double h, const model::RobotPose& pose) {
  // Facing direction n = -(sin h, 0, cos h); the billboard's right-hand edge is perpendicular.
  const Eigen::Vector3d right(std::cos(heading), 0.0, -std::sin(heading));
  const Eigen::Vector3d up(0.0, 1.0, 0.0);
  const Eigen::Vector3d corners[4] = {centre - right * w / 2 + up * h / 2, centre + right * w / 2 + up * h / 2,
                                      centre + right * w / 2 - up * h / 2, centre - right * w / 2 - up * h / 2};
  std::vector<cv::Point2f> dst;
  for (const auto& corner : corners) {
    const Eigen::Vector3d xc = model::camera_point(corner, pose, geometry_);
    if (xc.z() < 0.05) return;  // behind the camera: nothing to draw
    const double u = camera_.cx - camera_.intrinsics.fx * xc.x() / xc.z();
    const double v = camera_.cy - camera_.intrinsics.fy * xc.y() / xc.z();
    dst.emplace_back(static_cast<float>(u), static_cast<float>(v));
  }
  // Image x grows with -x_c (left in the world is left in the image when facing the camera), so
  // the photo's left edge goes to the billboard corner with the larger world x.
  const std::vector<cv::Point2f> src{{0.f, 0.f},
                                     {static_cast<float>(photo.cols), 0.f},
                                     {static_cast<float>(photo.cols), static_cast<float>(photo.rows)},
                                     {0.f, static_cast<float>(photo.rows)}};
  const std::vector<cv::Point2f> d2{dst[1], dst[0], dst[3], dst[2]};
  const cv::Mat hmat = cv::getPerspectiveTransform(src, d2);
  cv::Mat warped, mask;
  cv::warpPerspective(photo, warped, hmat, frame_.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  cv::warpPerspective(cv::Mat(photo.size(), CV_8UC1, cv::Scalar(255)), mask, hmat, frame_.size(), cv::INTER_NEAREST);
  warped.copyTo(frame_, mask);
}

void RenderSource::render(double t, const model::RobotPose& pose) {
  background_.copyTo(frame_);
  const PersonSample p = person_at(person_, t);
  // The billboard's yaw: toward the camera (a person talking to the robot), or along -heading (a
  // person walking past turns the face away).
  const double toward = std::atan2(pose.x - p.position.x(), pose.z - p.position.z()) + M_PI;
  const double h = config_.face_camera ? toward : (person_.motion == PersonMotion::Static ? 0.0 : p.heading);
  const bool hidden = config_.face_hidden_from >= 0 && t >= config_.face_hidden_from && t < config_.face_hidden_until;
  if (!hidden) draw_billboard(face_, p.position, h, extent_w_, extent_h_, pose);
  if (!companion_.empty()) {
    // To the person's right: the billboard's right-hand edge points to the image's left.
    const Eigen::Vector3d right(std::cos(h), 0.0, -std::sin(h));
    const double w = config_.companion_width, ch = w * companion_.rows / companion_.cols;
    draw_billboard(companion_, p.position - right * config_.companion_offset, h, w, ch, pose);
  }
  if (config_.blur > 0) cv::GaussianBlur(frame_, frame_, cv::Size(), config_.blur);
  if (config_.brightness != 1.0) frame_.convertTo(frame_, -1, config_.brightness, 0.0);
  if (config_.noise > 0) {
    cv::Mat n(frame_.size(), CV_16SC3);
    cv::randn(n, 0, config_.noise);
    cv::Mat f16;
    frame_.convertTo(f16, CV_16SC3);
    f16 += n;
    f16.convertTo(frame_, CV_8UC3);
  }
}

FaceMeasurement RenderSource::observe(std::int64_t stamp_ns, const model::RobotPose& pose) {
  const double t = static_cast<double>(stamp_ns) * 1e-9;
  cv::setRNGSeed(static_cast<int>(rng_() & 0x7FFFFFFF));
  render(t, pose);
  return pipeline_.process(frame_, t);
}

}  // namespace facetrack::camera_face_detector

#include "facetrack/camera_face_detector/tracker.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>

#include "facetrack/camera_face_detector/cascade.h"

namespace facetrack::camera_face_detector {

namespace {
const cv::Size kWindow(9, 9);  // Lucas-Kanade window, px at flow scale
constexpr int kLevels = 2;     // pyramid levels above the crop: motion up to about 4 * 9 px

float median_of(std::vector<float>& v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}
}  // namespace

FaceTracker::FaceTracker(const TrackerConfig& config, FaceDetector& full, FaceDetector& roi)
    : config_(config), full_(full), roi_(roi) {}

FaceBox FaceTracker::box() const {
  const double w = x_(2), h = w * aspect_;
  return {x_(0) - w / 2, x_(1) - h / 2, w, h, 1.0};
}

void FaceTracker::predict(double t) {
  const double dt = std::clamp(t - t_, 0.0, 1.0);
  t_ = t;
  Eigen::Matrix<double, 6, 6> f = Eigen::Matrix<double, 6, 6>::Identity();
  f.topRightCorner<3, 3>() = Eigen::Matrix3d::Identity() * dt;
  const double q = config_.process_noise;
  Eigen::Matrix<double, 6, 6> qm = Eigen::Matrix<double, 6, 6>::Zero();
  qm.topLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() * (q * dt * dt * dt / 3);
  qm.topRightCorner<3, 3>() = qm.bottomLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() * (q * dt * dt / 2);
  qm.bottomRightCorner<3, 3>() = Eigen::Matrix3d::Identity() * (q * dt);
  x_ = f * x_;
  p_ = f * p_ * f.transpose() + qm;
}

void FaceTracker::correct(const FaceBox& b) {
  const Eigen::Vector3d z(b.left + b.width / 2, b.top + b.height / 2, b.width);
  const Eigen::Matrix3d r = Eigen::Matrix3d::Identity() * (config_.measurement_noise * config_.measurement_noise);
  const Eigen::Matrix3d s = p_.topLeftCorner<3, 3>() + r;
  const Eigen::Matrix<double, 6, 3> k = p_.leftCols<3>() * s.llt().solve(Eigen::Matrix3d::Identity());
  x_ += k * (z - x_.head<3>());
  p_ -= k * p_.topRows<3>();
  aspect_ = b.width > 0 ? 0.8 * aspect_ + 0.2 * (b.height / b.width) : aspect_;
}

bool FaceTracker::Refused::recent(double now) const { return t >= 0 && now - t < 1.0; }

int FaceTracker::pick(const std::vector<FaceBox>& faces, const cv::Size& frame, double t) const {
  int best = -1;
  double best_score = -1e300;
  const double cx = frame.width / 2.0, cy = frame.height / 2.0;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const FaceBox& f = faces[i];
    if (f.confidence < config_.min_confidence) continue;
    const bool refused = std::any_of(refused_.begin(), refused_.end(), [&](const Refused& r) {
      // The same box again (a still cat); a better box of what was refused (the front model's
      // coarse box of a small face, now the back model's) gets its own second look.
      return r.recent(t) && iou(r.box, f) > 0.6;
    });
    if (refused) continue;
    double score = 0;
    switch (config_.first_pick) {
      case FirstPick::Largest:
        score = f.width * f.height;
        break;
      case FirstPick::Central:
        score = -std::hypot(f.left + f.width / 2 - cx, f.top + f.height / 2 - cy);
        break;
      case FirstPick::Confident:
        // Confidence first; an implausibly large "face" (a false positive in a crowd) is penalised.
        score = f.confidence - (f.width > config_.max_width_fraction * frame.width ? 1.0 : 0.0);
        break;
    }
    if (score > best_score) {
      best_score = score;
      best = static_cast<int>(i);
    }
  }
  return best;
}

int FaceTracker::match(const std::vector<FaceBox>& faces, const FaceBox& predicted) const {
  const double px = predicted.left + predicted.width / 2, py = predicted.top + predicted.height / 2;
  int best = -1;
  double best_cost = 1e300;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const FaceBox& f = faces[i];
    if (f.confidence < config_.min_confidence) continue;
    const double d = std::hypot(f.left + f.width / 2 - px, f.top + f.height / 2 - py);
    const double size_ratio = f.width / std::max(1.0, predicted.width);
    // The same person: near the prediction and of a similar size.
    if (d > 0.8 * std::max(predicted.width, 20.0) || size_ratio < 0.5 || size_ratio > 2.0) continue;
    const double cost = d - 10.0 * iou(f, predicted);
    if (cost < best_cost) {
      best_cost = cost;
      best = static_cast<int>(i);
    }
  }
  return best;
}

cv::Rect FaceTracker::region(const FaceBox& b, const cv::Size& frame) const {
  const double side = config_.roi_scale * std::max(b.width, b.height);
  const cv::Rect r(static_cast<int>(b.left + b.width / 2 - side / 2), static_cast<int>(b.top + b.height / 2 - side / 2),
                   static_cast<int>(side), static_cast<int>(side));
  return r & cv::Rect(0, 0, frame.width, frame.height);
}

void FaceTracker::search_roi(const cv::Mat& frame, const FaceBox& p) {
  // A region around the box, resized up to the front model's 128 px input so a small face fills
  // it (to 256 first cost a second resize in the model, 0.1 ms on every ROI frame).
  const cv::Rect roi = region(p, frame.size());
  faces_.clear();
  if (roi.width < 8 || roi.height < 8) return;
  const double up = std::max(1.0, 128.0 / std::max(roi.width, roi.height));
  cv::resize(frame(roi), crop_, cv::Size(), up, up, cv::INTER_LINEAR);
  roi_.detect(crop_, faces_);
  for (auto& f : faces_) {
    f.left = roi.x + f.left / up;
    f.top = roi.y + f.top / up;
    f.width /= up;
    f.height /= up;
  }
}

void FaceTracker::keep_for_flow(const cv::Mat& frame, const FaceBox& b) {
  // A new crop around the face for the next flow step, every frame: a face off the crop's centre
  // tracked worse (RMS d_e 8 px instead of 1.3 px on the render scenario with a turning face).
  const cv::Rect roi = region(b, frame.size());
  // Scaled by the box's mean side: a face's box is taller than wide, and by its width alone the
  // crop was 1.9 times the pixels (flow slower), by its height the scale followed the face worse.
  const double scale = std::min(1.0, config_.flow_face_width / std::max(1.0, std::sqrt(b.width * b.height)));
  const cv::Size size(static_cast<int>(roi.width * scale), static_cast<int>(roi.height * scale));
  flow_ready_ = size.width >= 16 && size.height >= 16;
  if (!flow_ready_) return;
  cv::cvtColor(frame(roi), grey_, cv::COLOR_BGR2GRAY);
  cv::resize(grey_, small_, size, 0, 0, cv::INTER_AREA);
  cv::buildOpticalFlowPyramid(small_, prev_pyramid_, kWindow, kLevels);
  flow_roi_ = roi;
  flow_scale_ = scale;
  flow_box_ = b;
}

bool FaceTracker::flow(const cv::Mat& frame, FaceBox& moved) {
  if ((flow_roi_ & cv::Rect(0, 0, frame.cols, frame.rows)) != flow_roi_) return false;
  cv::cvtColor(frame(flow_roi_), grey_, cv::COLOR_BGR2GRAY);
  cv::resize(grey_, small_, prev_pyramid_[0].size(), 0, 0, cv::INTER_AREA);
  cv::buildOpticalFlowPyramid(small_, pyramid_, kWindow, kLevels);
  const double s = flow_scale_;
  const double bx = (flow_box_.left - flow_roi_.x) * s, by = (flow_box_.top - flow_roi_.y) * s;
  const double bw = flow_box_.width * s, bh = flow_box_.height * s;
  constexpr int kGrid = 10;
  points_.clear();
  for (int i = 0; i < kGrid; ++i)
    for (int j = 0; j < kGrid; ++j)  // inside the box, clear of its edges (hair, background)
      points_.emplace_back(static_cast<float>(bx + bw * (0.15 + 0.7 * (j + 0.5) / kGrid)),
                           static_cast<float>(by + bh * (0.15 + 0.7 * (i + 0.5) / kGrid)));
  const cv::TermCriteria stop(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 0.03);
  cv::calcOpticalFlowPyrLK(prev_pyramid_, pyramid_, points_, forward_, status_, errors_, kWindow, kLevels, stop);
  cv::calcOpticalFlowPyrLK(pyramid_, prev_pyramid_, forward_, backward_, status_back_, errors_, kWindow, kLevels, stop);
  // Forward-backward error: a point that does not come back to where it started slid off.
  values_.clear();
  for (std::size_t k = 0; k < points_.size(); ++k)
    if (status_[k] && status_back_[k]) values_.push_back(static_cast<float>(cv::norm(backward_[k] - points_[k])));
  if (values_.size() < points_.size() / 4) return false;
  const float fb_median = median_of(values_);
  if (fb_median > config_.flow_max_error) return false;
  std::size_t kept = 0;
  for (std::size_t k = 0; k < points_.size(); ++k)
    if (status_[k] && status_back_[k] && cv::norm(backward_[k] - points_[k]) <= fb_median) {
      points_[kept] = points_[k];
      forward_[kept] = forward_[k];
      ++kept;
    }
  if (kept < 8) return false;
  values_.clear();
  for (std::size_t k = 0; k < kept; ++k) values_.push_back(forward_[k].x - points_[k].x);
  const double dx = median_of(values_);
  values_.clear();
  for (std::size_t k = 0; k < kept; ++k) values_.push_back(forward_[k].y - points_[k].y);
  const double dy = median_of(values_);
  // Scale: how much the distances between pairs of points grew, robust to a few bad pairs.
  values_.clear();
  for (std::size_t a = 0; a < kept; ++a)
    for (std::size_t b = a + 1; b < kept; ++b) {
      const double before = cv::norm(points_[a] - points_[b]);
      if (before > 2.0) values_.push_back(static_cast<float>(cv::norm(forward_[a] - forward_[b]) / before));
    }
  if (values_.size() < 8) return false;
  const double scale = median_of(values_);
  if (scale < 0.8 || scale > 1.25) return false;
  const double cx = flow_roi_.x + (bx + bw / 2 + dx) / s, cy = flow_roi_.y + (by + bh / 2 + dy) / s;
  if (cx < 0 || cy < 0 || cx >= frame.cols || cy >= frame.rows) return false;
  const double w = flow_box_.width * scale, h = flow_box_.height * scale;
  moved = {cx - w / 2, cy - h / 2, w, h, confidence_};
  return true;
}

TrackResult FaceTracker::start_on_candidate(const cv::Mat& frame, double t) {
  has_candidate_ = false;
  TrackResult out;
  out.detector_ran = true;
  out.face_count = face_count_;
  FaceBox f;
  if (!full_.confirm(frame, candidate_, f) || f.confidence < config_.min_confidence) {
    // Not a face: it is passed over for a second, so the next search can pick another one.
    refused_[refused_next_++ % refused_.size()] = {candidate_, t};
    missed_ = true;  // the next frame searches the whole frame again
    return out;
  }
  x_.setZero();
  x_.head<3>() << f.left + f.width / 2, f.top + f.height / 2, f.width;
  p_ = Eigen::Matrix<double, 6, 6>::Identity() * 100.0;
  aspect_ = f.height / std::max(1.0, f.width);
  t_ = t;
  id_ = next_id_++;
  has_track_ = true;
  confidence_ = f.confidence;
  unconfirmed_since_ = -1.0;
  if (config_.flow) keep_for_flow(frame, f);
  last_seen_ = t;
  missed_ = false;
  out.tracking = out.measured = true;
  out.by = Measured::Detector;
  out.box = box();
  out.box.confidence = confidence_;
  out.track_id = id_;
  return out;
}

TrackResult FaceTracker::update(const cv::Mat& frame, double t) {
  TrackResult out;
  if (frame.empty() || frame.type() != CV_8UC3) return out;
  ++frame_;
  ++since_full_;
  if (has_track_) predict(t);

  // A miss searches the whole next frame: the face may have moved beyond the region (a cut).
  const bool full =
      !has_track_ || missed_ || since_full_ >= static_cast<std::uint32_t>(std::max(1, config_.redetect_every));
  // Flow first on other frames; on full frames only if the detector does not find the track.
  FaceBox flowed;
  bool flow_tried = false, flow_ok = false;
  const auto try_flow = [&] {
    if (!flow_tried) flow_ok = has_track_ && config_.flow && flow_ready_ && flow(frame, flowed);
    flow_tried = true;
    return flow_ok;
  };
  const bool roi = !full && (refine_ || !try_flow());
  refine_ = false;
  out.full_frame = full;
  out.detector_ran = full || roi;
  faces_.clear();
  if (!has_track_ && has_candidate_) return start_on_candidate(frame, t);
  if (full) {
    since_full_ = 0;
    // After a refused pick every model looks: the cheap pass may see only what was refused.
    const bool thorough = std::any_of(refused_.begin(), refused_.end(), [&](const Refused& r) { return r.recent(t); });
    full_.coarse(frame, faces_, thorough);
    face_count_ = static_cast<std::uint32_t>(std::count_if(
        faces_.begin(), faces_.end(), [&](const FaceBox& f) { return f.confidence >= config_.min_confidence; }));
  } else if (roi) {
    search_roi(frame, box());
  }

  int found = has_track_ && out.detector_ran ? match(faces_, box()) : -1;
  // Flow alone carries a track the detector cannot find for stickiness s at most.
  if (found < 0 && out.detector_ran && has_track_ && unconfirmed_since_ < 0) unconfirmed_since_ = t;
  const bool carried =
      found < 0 && has_track_ && try_flow() && (unconfirmed_since_ < 0 || t - unconfirmed_since_ <= config_.stickiness);
  if (found < 0 && !carried && has_track_ && t - last_seen_ > config_.stickiness) has_track_ = false;
  if (!has_track_ && full) {
    // A new track needs evidence: the pick gets a second look on the next frame first.
    const int best = pick(faces_, frame.size(), t);
    if (best >= 0) {
      candidate_ = faces_[static_cast<std::size_t>(best)];
      has_candidate_ = true;
    }
  }
  // A face in a whole frame is small in the network's input and its box is coarse (its width off
  // by 10-30% at 320x240), and flow would carry that error: the next frame measures it again on
  // a crop. Meanwhile a track flow still follows keeps flow's box.
  const bool coarse = full && found >= 0, detected = found >= 0;
  const bool use_flow = (!detected && carried) || (coarse && try_flow());
  if (has_track_ && (detected || carried)) {
    const FaceBox raw = use_flow ? flowed : faces_[static_cast<std::size_t>(found)];
    if (detected) {
      confidence_ = faces_[static_cast<std::size_t>(found)].confidence;
      unconfirmed_since_ = -1.0;
    }
    correct(raw);
    if (config_.flow) keep_for_flow(frame, raw);
    last_seen_ = t;
    out.measured = true;
    out.by = use_flow ? Measured::Flow : Measured::Detector;
    refine_ = coarse;
    out.box = box();
    out.box.confidence = confidence_;
  } else {
    flow_ready_ = false;
    if (has_track_) {
      out.box = box();
      out.box.confidence = 0.0;
    }
  }
  missed_ = !out.measured;
  out.tracking = has_track_;
  out.track_id = has_track_ ? id_ : -1;
  out.face_count = face_count_;
  return out;
}

}  // namespace facetrack::camera_face_detector

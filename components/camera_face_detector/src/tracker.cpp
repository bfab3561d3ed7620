#include "facetrack/camera_face_detector/tracker.h"

#include <opencv2/imgproc.hpp>

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>

#include "facetrack/camera_face_detector/cascade.h"

namespace facetrack::camera_face_detector {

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

int FaceTracker::pick(const std::vector<FaceBox>& faces, const cv::Size& frame) const {
  int best = -1;
  double best_score = -1e300;
  const double cx = frame.width / 2.0, cy = frame.height / 2.0;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const FaceBox& f = faces[i];
    if (f.confidence < config_.min_confidence) continue;
    double score = 0;
    switch (config_.first_pick) {
      case FirstPick::Largest: score = f.width * f.height; break;
      case FirstPick::Central: score = -std::hypot(f.left + f.width / 2 - cx, f.top + f.height / 2 - cy); break;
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

int FaceTracker::match(const std::vector<FaceBox>& faces) const {
  const FaceBox predicted = box();
  int best = -1;
  double best_cost = 1e300;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const FaceBox& f = faces[i];
    if (f.confidence < config_.min_confidence) continue;
    const double d = std::hypot(f.left + f.width / 2 - x_(0), f.top + f.height / 2 - x_(1));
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

TrackResult FaceTracker::update(const cv::Mat& frame, double t) {
  TrackResult out;
  if (frame.empty() || frame.type() != CV_8UC3) return out;
  // A miss searches the whole next frame: the face may have moved beyond the region (a cut).
  const bool full = !has_track_ || missed_ ||
                    frame_ % static_cast<std::uint32_t>(std::max(1, config_.redetect_every)) == 0;
  ++frame_;
  out.full_frame = full;
  if (has_track_) predict(t);

  if (full) {
    full_.detect(frame, faces_);
    face_count_ = static_cast<std::uint32_t>(
        std::count_if(faces_.begin(), faces_.end(), [&](const FaceBox& f) { return f.confidence >= config_.min_confidence; }));
  } else {
    // Search a region around the prediction, resized so a small face fills the ROI detector.
    const FaceBox p = box();
    const double side = config_.roi_scale * std::max(p.width, p.height);
    cv::Rect roi(static_cast<int>(p.left + p.width / 2 - side / 2), static_cast<int>(p.top + p.height / 2 - side / 2),
                 static_cast<int>(side), static_cast<int>(side));
    roi &= cv::Rect(0, 0, frame.cols, frame.rows);
    faces_.clear();
    if (roi.width >= 8 && roi.height >= 8) {
      const double up = std::max(1.0, 256.0 / std::max(roi.width, roi.height));
      cv::resize(frame(roi), crop_, cv::Size(), up, up, cv::INTER_LINEAR);
      roi_.detect(crop_, faces_);
      for (auto& f : faces_) {
        f.left = roi.x + f.left / up;
        f.top = roi.y + f.top / up;
        f.width /= up;
        f.height /= up;
      }
    }
  }

  int found = has_track_ ? match(faces_) : -1;
  if (found < 0 && has_track_ && t - last_seen_ > config_.stickiness) has_track_ = false;
  if (!has_track_ && full) {
    found = pick(faces_, frame.size());
    if (found >= 0) {
      const FaceBox& f = faces_[static_cast<std::size_t>(found)];
      x_.setZero();
      x_.head<3>() << f.left + f.width / 2, f.top + f.height / 2, f.width;
      p_ = Eigen::Matrix<double, 6, 6>::Identity() * 100.0;
      aspect_ = f.height / std::max(1.0, f.width);
      t_ = t;
      id_ = next_id_++;
      has_track_ = true;
    }
  }
  if (found >= 0 && has_track_) {
    correct(faces_[static_cast<std::size_t>(found)]);
    last_seen_ = t;
    out.measured = true;
    out.box = box();
    out.box.confidence = faces_[static_cast<std::size_t>(found)].confidence;
  } else if (has_track_) {
    out.box = box();
    out.box.confidence = 0.0;
  }
  missed_ = !out.measured;
  out.tracking = has_track_;
  out.track_id = has_track_ ? id_ : -1;
  out.face_count = face_count_;
  return out;
}

}  // namespace facetrack::camera_face_detector

#include "facetrack/tracking_controller/controller.h"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>

namespace facetrack::tracking_controller {

TrackingController::TrackingController(const TrackingControllerConfig& config)
    : config_(config),
      rates_(config.rho.cwiseProduct(config.beta)),
      estimator_(config.estimator, config.model.intrinsics, config.geometry) {}

bool TrackingController::law(const Eigen::Vector3d& x_i, const model::RobotPose& pose, const Eigen::Vector3d& v_head,
                             double dt, ControllerOutput& out) const {
  const model::ImageModel m = model::image_model(x_i, pose.phi, pose.theta, v_head, config_.model);
  out.b = m.b;
  // K X_e - A_i X_f - C_i with K = diag(ρβ + A): the error rates the law asks for.
  const Eigen::Vector3d x_e = config_.desired - x_i;
  const Eigen::Vector3d rhs = (rates_ + m.a_diag).cwiseProduct(x_e) - m.a_diag.cwiseProduct(config_.desired) - m.c;
  const Eigen::PartialPivLU<Eigen::Matrix3d> lu(m.b);
  const Eigen::Vector3d u_centre = lu.solve(Eigen::Vector3d(rhs.x(), rhs.y(), 0.0));
  const Eigen::Vector3d u_approach = lu.solve(Eigen::Vector3d(0.0, 0.0, rhs.z()));
  if (!u_centre.allFinite() || !u_approach.allFinite()) return false;
  out.u = limit_prioritised(u_centre, u_approach, pose.phi, dt, config_.limits);
  return true;
}

bool TrackingController::plausible(const Eigen::Vector3d& x_i) const {
  const ImageBounds& b = config_.image;
  const double fx_f = config_.model.intrinsics.fx * config_.model.intrinsics.face_width;
  const double half = x_i.z() / 2.0;
  return x_i.z() >= fx_f / b.farthest && x_i.z() <= fx_f / b.nearest && x_i.x() >= -b.cx - half &&
         x_i.x() <= b.width - b.cx + half && x_i.y() >= b.cy - b.height - half && x_i.y() <= b.cy + half;
}

Eigen::Vector3d TrackingController::pid(const Eigen::Vector3d& x_e, double dt) {
  const PidGains& g = config_.pid;
  const double lim = g.integral_limit;
  pid_integral_ = (pid_integral_ + x_e * dt).cwiseMax(-lim).cwiseMin(lim);
  const Eigen::Vector3d deriv = (x_e - pid_prev_error_) / dt;
  pid_prev_error_ = x_e;
  const Eigen::Vector3d e = g.kp.cwiseProduct(x_e) + g.ki.cwiseProduct(pid_integral_) + g.kd.cwiseProduct(deriv);
  return {e.z(), e.x(), -e.y()};  // (v from d_e, w from x_e, w_t against y_e)
}

void TrackingController::halt() {
  u_prev_.setZero();
  pid_integral_.setZero();
  pid_prev_error_.setZero();
}

ControllerOutput TrackingController::step(const ControllerInput& in) {
  // A stamp from the future or from too long ago: refused before it can touch dt or the estimator.
  if (in.received_ns != 0) {
    // In double: a stranger's stamp may be anything, and an int64 difference could overflow.
    const double age = (static_cast<double>(in.received_ns) - static_cast<double>(in.stamp_ns)) * 1e-9;
    if (age > config_.max_observation_age || age < -config_.max_observation_lead) {
      ControllerOutput out;
      out.mode = Mode::InvalidInput;
      const double dt = config_.period;
      out.u = limit_scaled(limit_rate(u_prev_, Eigen::Vector3d::Zero(), dt, config_.limits),
                           std::isfinite(in.pose.phi) ? in.pose.phi : 0.0, dt, config_.limits);
      u_prev_ = out.u;
      consecutive_ = false;
      return out;
    }
  }
  double dt = config_.period;
  if (stepped_) dt = std::clamp(seconds_between(last_stamp_ns_, in.stamp_ns), 1e-4, 0.5);
  last_stamp_ns_ = in.stamp_ns;
  stepped_ = true;
  const double t = static_cast<double>(in.stamp_ns) * 1e-9;
  const model::RobotPose& pose = in.pose;

  ControllerOutput out;
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  const bool pose_ok =
      std::isfinite(pose.phi) && std::isfinite(pose.theta) && std::isfinite(pose.z) && std::isfinite(pose.x);
  const bool finite = in.x_i.allFinite() && in.v_head.allFinite() && pose_ok;

  if (in.detected && (!finite || in.x_i.z() <= 0.0 || !plausible(in.x_i))) {
    out.mode = Mode::InvalidInput;  // dropped: nothing of it reaches the estimator or the law
    consecutive_ = false;
  } else if (in.detected) {
    seen_ = true;
    last_seen_ns_ = in.stamp_ns;
    // Low-passed: one frame's detector jitter must not decide where SEARCH turns.
    image_velocity_ = consecutive_ ? Eigen::Vector3d(0.7 * image_velocity_ + 0.3 * (in.x_i - measured_x_i_) / dt)
                                   : Eigen::Vector3d::Zero();
    consecutive_ = true;
    measured_x_i_ = in.x_i;
    last_x_i_ = in.x_i;
    estimator_.update(t, in.x_i, pose);
    switch (config_.velocity_source) {
      case VelocitySource::Zero:
        break;
      case VelocitySource::Estimate:
        out.v_head = estimator_.velocity();
        out.v_head_std = estimator_.velocity_std().cwiseMin(1e6);
        break;
      case VelocitySource::Truth:
        out.v_head = in.v_head;
        break;
    }
    out.x_e = config_.desired - in.x_i;
    out.si = model::singularity_index(in.x_i, pose.phi, config_.model);
    // Hysteresis: leave the fallback only well clear of the surface.
    const double leave = config_.si_threshold + (pid_active_ ? config_.si_hysteresis : 0.0);
    bool use_pid = !(out.si >= leave);
    if (!use_pid && law(in.x_i, pose, out.v_head, dt, out)) {
      target = out.u;
      out.mode = Mode::Tracking;
    } else {
      use_pid = true;
    }
    if (use_pid) {
      if (!pid_active_) {
        pid_integral_.setZero();
        pid_prev_error_ = out.x_e;
      }
      out.b = model::image_model(in.x_i, pose.phi, pose.theta, out.v_head, config_.model).b;
      target = limit_scaled(pid(out.x_e, dt), pose.phi, dt, config_.limits);
      out.mode = Mode::PidFallback;
    }
    pid_active_ = use_pid;
  } else if (!seen_) {
    out.mode = Mode::NoFace;
  } else {
    consecutive_ = false;
    const double lost = seconds_between(last_seen_ns_, in.stamp_ns);
    const LostFace& lf = config_.lost;
    if (lost <= lf.hold_time) {
      // Coast: carry the last image state forward with the model (3) and the command in force.
      const Eigen::Vector3d v_head = config_.velocity_source == VelocitySource::Zero    ? Eigen::Vector3d::Zero()
                                     : config_.velocity_source == VelocitySource::Truth ? in.v_head
                                                                                        : estimator_.velocity();
      const model::ImageModel m = model::image_model(last_x_i_, pose.phi, pose.theta, v_head, config_.model);
      const Eigen::Vector3d predicted = last_x_i_ + dt * (m.a_diag.cwiseProduct(last_x_i_) + m.b * u_prev_ + m.c);
      if (predicted.allFinite() && predicted.z() > 0.0) last_x_i_ = predicted;
      out.x_e = config_.desired - last_x_i_;
      out.si = model::singularity_index(last_x_i_, pose.phi, config_.model);
      out.v_head = v_head;
      if (out.si >= config_.si_threshold && law(last_x_i_, pose, v_head, dt, out)) target = out.u;
      out.mode = Mode::Hold;
    } else if (lost <= lf.hold_time + lf.search_time) {
      // Toward where the face is expected: its last measurement carried on at its image velocity.
      // Right of centre means turn right (w < 0); within the deadband, wait instead.
      // Carried on for at most hold_time: longer, a small velocity error would decide alone.
      const Eigen::Vector3d expected = measured_x_i_ + image_velocity_ * std::min(lost, lf.hold_time);
      const auto toward = [&](double v) { return v > lf.search_deadband ? 1.0 : v < -lf.search_deadband ? -1.0 : 0.0; };
      const double side = -toward(expected.x());
      const double up = toward(expected.y());
      target = limit_scaled({0.0, side * lf.search_w, up * lf.search_w_t}, pose.phi, dt, config_.limits);
      out.mode = Mode::Search;
    } else {
      out.mode = Mode::Stopped;
    }
  }

  out.u = limit_rate(u_prev_, target, dt, config_.limits);
  // The rate limit starts from a command inside the limits, and targets are inside them, so the
  // result is too; the tilt-angle bound moves with φ, so apply it once more.
  out.u = limit_scaled(out.u, pose_ok ? pose.phi : 0.0, dt, config_.limits);
  u_prev_ = out.u;
  return out;
}

}  // namespace facetrack::tracking_controller

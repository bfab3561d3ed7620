#include "facetrack/tracking_controller/controller.h"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>

namespace facetrack::tracking_controller {

const char* mode_name(Mode m) {
  switch (m) {
    case Mode::Starting: return "STARTING";
    case Mode::Tracking: return "TRACKING";
    case Mode::PidFallback: return "PID_FALLBACK";
    case Mode::Hold: return "HOLD";
    case Mode::Search: return "SEARCH";
    case Mode::Stopped: return "STOPPED";
    case Mode::NoFace: return "NO_FACE";
    case Mode::InvalidInput: return "INVALID_INPUT";
    case Mode::Singular: return "SINGULAR";
  }
  return "UNKNOWN";
}

TrackingController::TrackingController(const TrackingControllerConfig& config)
    : config_(config), rates_(config.rho.cwiseProduct(config.beta)) {}

ControllerOutput TrackingController::step(const ControllerInput& in) const {
  ControllerOutput out;
  if (!in.detected) {
    out.mode = Mode::NoFace;
    return out;
  }
  const bool finite = in.x_i.allFinite() && std::isfinite(in.phi) && std::isfinite(in.theta) &&
                      in.v_head.allFinite();
  if (!finite || in.x_i.z() <= 0.0) {
    out.mode = Mode::InvalidInput;
    return out;
  }

  out.x_e = config_.desired - in.x_i;
  const model::ImageModel m = model::image_model(in.x_i, in.phi, in.theta, in.v_head, config_.model);
  out.b = m.b;
  out.si = model::singularity_index(in.x_i, in.phi, config_.model);
  if (!(out.si >= config_.si_threshold)) {
    out.mode = Mode::Singular;
    return out;
  }

  // K X_e - A_i X_f - C_i with K = diag(ρβ + A).
  const Eigen::Vector3d rhs = (rates_ + m.a_diag).cwiseProduct(out.x_e) -
                              m.a_diag.cwiseProduct(config_.desired) - m.c;
  const Eigen::PartialPivLU<Eigen::Matrix3d> lu(m.b);
  const Eigen::Vector3d u = lu.solve(rhs);
  if (!u.allFinite()) {
    out.mode = Mode::Singular;
    return out;
  }
  const Limits& l = config_.limits;
  out.u << std::clamp(u.x(), -l.v_max, l.v_max), std::clamp(u.y(), -l.w_max, l.w_max),
      std::clamp(u.z(), -l.w_t_max, l.w_t_max);
  out.mode = Mode::Tracking;
  return out;
}

}  // namespace facetrack::tracking_controller

// The visual tracking controller's DDS-free core.
//
// Inputs:  one face measurement X_i = (x_i, y_i, d_x) in px (paper's signs: right and up are
//          positive), the tilt φ and heading θ in rad (from RobotState), and the head velocity V_h
//          in m/s in world coordinates (zero for law (22)).
// Outputs: u = (v m/s, w rad/s, w_t rad/s), X_e = X_f - X_i in px (4), B_i of (3), SI in px (10),
//          and the mode that says which law produced u, or why u is zero.
//
// Law (11): u = B_i^-1 (K X_e - A_i X_f - C_i) with K = diag(ρ_j β_j + A_j), which makes each
// error decay as exp(-ρ_j β_j t), equation (20). With V_h = 0, A_i = C_i = 0 and (11) is (22).
// Below si_threshold the matrix is close to singular (9) and u is zeroed; the PID fallback will
// take that place. Every u leaving step() is finite and inside the configured limits.
#pragma once

#include <Eigen/Core>

#include "facetrack/model/image_model.h"

namespace facetrack::tracking_controller {

// Values match facetrack::msg::ControllerMode (static_asserts in the adapter).
enum class Mode {
  Starting = 0,
  Tracking = 1,
  PidFallback = 2,
  Hold = 3,
  Search = 4,
  Stopped = 5,
  NoFace = 6,
  InvalidInput = 7,
  Singular = 8,
};

const char* mode_name(Mode m);

enum class VelocitySource {
  Zero,   // law (22): V_h taken as zero, as in the paper's experiment (21)
  Truth,  // law (11) fed the simulator's true V_h (comparison only; sim runs)
};

struct Limits {
  double v_max = 0.5;    // m/s, forward speed
  double w_max = 1.5;    // rad/s, yaw rate
  double w_t_max = 1.0;  // rad/s, tilt rate
};

struct TrackingControllerConfig {
  model::ImageModelParams model;                   // f_x, f_y (px), F (m), δy (m)
  Eigen::Vector3d desired{0.0, 0.0, 40.0};         // px, X_f (Table I)
  Eigen::Vector3d rho{0.1, 0.25, 0.05};            // (ρ_1, ρ_2, ρ_3), Table I
  Eigen::Vector3d beta{4.0, 6.0, 4.0};             // (β_1, β_2, β_3), Table I
  VelocitySource velocity_source = VelocitySource::Zero;
  double si_threshold = 30.0;                      // px
  Limits limits;
};

struct ControllerInput {
  bool detected = false;
  Eigen::Vector3d x_i = Eigen::Vector3d::Zero();     // px
  double phi = 0.0;                                  // rad
  double theta = 0.0;                                // rad
  Eigen::Vector3d v_head = Eigen::Vector3d::Zero();  // m/s, world
};

struct ControllerOutput {
  Eigen::Vector3d u = Eigen::Vector3d::Zero();
  Eigen::Vector3d x_e = Eigen::Vector3d::Zero();
  Eigen::Matrix3d b = Eigen::Matrix3d::Zero();
  double si = 0.0;
  Mode mode = Mode::Starting;
};

class TrackingController {
 public:
  explicit TrackingController(const TrackingControllerConfig& config);
  // One control step. Allocates nothing.
  ControllerOutput step(const ControllerInput& in) const;
  const TrackingControllerConfig& config() const { return config_; }

 private:
  TrackingControllerConfig config_;
  Eigen::Vector3d rates_;  // ρ_j β_j, 1/s
};

}  // namespace facetrack::tracking_controller

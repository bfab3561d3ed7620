// An online estimate of the person's head velocity V_h, the quantity law (11) needs and the paper
// could only set to zero (21).
//
// Inputs:  a detection X_i (px) with the robot pose and tilt at its capture time (odometry), and
//          the time step (s).
// Outputs: V_h in m/s in world coordinates, with its 1σ per axis.
//
// A constant-velocity Kalman filter on the head's world position p = camera frame back-projected
// through the pose: state (p, v), white-acceleration process noise of spectral density q
// (m²/s³), and a measurement covariance propagated from the pixel noise σ_px through the
// back-projection (depth from d_x: σ_z = z σ_px / d_x).
#pragma once

#include <Eigen/Core>

#include "facetrack/runtime/config_schema.h"

#include "facetrack/model/geometry.h"

namespace facetrack::tracking_controller {

struct EstimatorConfig {
  double process_noise = 0.002;  // m²/s³, q: a person walking at near-constant velocity
  double pixel_noise = 0.5;      // px, σ of x_i, y_i and d_x
  double max_gap = 1.0;          // s; after a longer gap without detections the filter restarts
};

inline void declare(config::Fields& f, EstimatorConfig& c) {
  f.field("process_noise", c.process_noise, "m²/s³", config::positive(), "a walker at near-constant velocity");
  f.field("pixel_noise", c.pixel_noise, "px", config::positive(), "measurement noise of x_i, y_i, d_x");
  f.field("max_gap", c.max_gap, "s", config::positive(), "without a face before the filter restarts");
}

class HeadVelocityEstimator {
 public:
  HeadVelocityEstimator(const EstimatorConfig& config, const model::Intrinsics& intrinsics,
                        const model::RobotGeometry& geometry);
  // One detection at time t (s). Allocates nothing.
  void update(double t, const Eigen::Vector3d& x_i, const model::RobotPose& pose);
  void reset() { initialised_ = false; }
  bool ready() const { return updates_ >= 2; }
  Eigen::Vector3d velocity() const { return ready() ? Eigen::Vector3d(x_.tail<3>()) : Eigen::Vector3d::Zero(); }
  Eigen::Vector3d velocity_std() const;
  Eigen::Vector3d position() const { return x_.head<3>(); }

 private:
  EstimatorConfig config_;
  model::Intrinsics intrinsics_;
  model::RobotGeometry geometry_;
  bool initialised_ = false;
  int updates_ = 0;
  double t_ = 0.0;
  Eigen::Matrix<double, 6, 1> x_ = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 6> p_ = Eigen::Matrix<double, 6, 6>::Identity();
};

}  // namespace facetrack::tracking_controller

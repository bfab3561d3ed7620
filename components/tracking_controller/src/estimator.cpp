#include "facetrack/tracking_controller/estimator.h"

#include <Eigen/Cholesky>

#include <cmath>

namespace facetrack::tracking_controller {

HeadVelocityEstimator::HeadVelocityEstimator(const EstimatorConfig& config, const model::Intrinsics& intrinsics,
                                             const model::RobotGeometry& geometry)
    : config_(config), intrinsics_(intrinsics), geometry_(geometry) {}

Eigen::Vector3d HeadVelocityEstimator::velocity_std() const {
  if (!ready()) return Eigen::Vector3d::Constant(INFINITY);
  return p_.bottomRightCorner<3, 3>().diagonal().cwiseSqrt();
}

void HeadVelocityEstimator::update(double t, const Eigen::Vector3d& x_i, const model::RobotPose& pose) {
  const Eigen::Vector3d x_c = model::camera_point_from_image(x_i, intrinsics_);
  const Eigen::Vector3d p = model::world_point(x_c, pose, geometry_);

  // Measurement covariance: pixel noise through the back-projection, rotated into the world.
  const double z = x_c.z(), d = x_i.z();
  const double fx = intrinsics_.fx, fy = intrinsics_.fy;
  Eigen::Matrix3d j;
  j << -z / fx, 0.0, x_i.x() * z / (fx * d), 0.0, z / fy, -x_i.y() * z / (fy * d), 0.0, 0.0, -z / d;
  const Eigen::Matrix3d rot_t = model::rotation(pose.phi, pose.theta).transpose();
  const double s2 = config_.pixel_noise * config_.pixel_noise;
  const Eigen::Matrix3d r = rot_t * (j * j.transpose() * s2) * rot_t.transpose() + Eigen::Matrix3d::Identity() * 1e-12;

  if (!initialised_ || t - t_ > config_.max_gap || t < t_) {
    x_.head<3>() = p;
    x_.tail<3>().setZero();
    p_.setZero();
    p_.topLeftCorner<3, 3>() = r;
    p_.bottomRightCorner<3, 3>() = Eigen::Matrix3d::Identity();  // (1 m/s)²: unknown velocity
    t_ = t;
    initialised_ = true;
    updates_ = 1;
    return;
  }

  const double dt = t - t_;
  t_ = t;
  Eigen::Matrix<double, 6, 6> f = Eigen::Matrix<double, 6, 6>::Identity();
  f.topRightCorner<3, 3>() = Eigen::Matrix3d::Identity() * dt;
  Eigen::Matrix<double, 6, 6> q = Eigen::Matrix<double, 6, 6>::Zero();
  const double qn = config_.process_noise;
  q.topLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() * (qn * dt * dt * dt / 3.0);
  q.topRightCorner<3, 3>() = Eigen::Matrix3d::Identity() * (qn * dt * dt / 2.0);
  q.bottomLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() * (qn * dt * dt / 2.0);
  q.bottomRightCorner<3, 3>() = Eigen::Matrix3d::Identity() * (qn * dt);
  x_ = f * x_;
  p_ = f * p_ * f.transpose() + q;

  // Position is measured directly: H = [I 0].
  const Eigen::Matrix3d s = p_.topLeftCorner<3, 3>() + r;
  const Eigen::Matrix<double, 6, 3> k = p_.leftCols<3>() * s.llt().solve(Eigen::Matrix3d::Identity());
  x_ += k * (p - x_.head<3>());
  const Eigen::Matrix<double, 6, 6> i_kh =
      Eigen::Matrix<double, 6, 6>::Identity() -
      k * (Eigen::Matrix<double, 3, 6>() << Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Zero()).finished();
  p_ = i_kh * p_ * i_kh.transpose() + k * r * k.transpose();  // Joseph form: stays symmetric
  ++updates_;
}

}  // namespace facetrack::tracking_controller

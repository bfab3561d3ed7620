#include "facetrack/model/geometry.h"

#include <cmath>

namespace facetrack::model {

Eigen::Matrix3d rotation(double phi, double theta) {
  const double sp = std::sin(phi), cp = std::cos(phi);
  const double st = std::sin(theta), ct = std::cos(theta);
  Eigen::Matrix3d r;
  r << ct, 0.0, -st, -sp * st, cp, -sp * ct, cp * st, sp, cp * ct;
  return r;
}

Eigen::Vector3d camera_point(const Eigen::Vector3d& head_world, const RobotPose& pose, const RobotGeometry& geometry) {
  const Eigen::Vector3d tilt_axis(pose.x, geometry.tilt_axis_height, pose.z);
  return rotation(pose.phi, pose.theta) * (head_world - tilt_axis) - Eigen::Vector3d(0.0, geometry.camera_offset, 0.0);
}

Eigen::Vector3d image_state(const Eigen::Vector3d& x_c, const Intrinsics& k) {
  return {-k.fx * x_c.x() / x_c.z(), k.fy * x_c.y() / x_c.z(), k.fx * k.face_width / x_c.z()};
}

Eigen::Vector3d camera_point_from_image(const Eigen::Vector3d& x_i, const Intrinsics& k) {
  const double z = k.fx * k.face_width / x_i.z();
  return {-x_i.x() * z / k.fx, x_i.y() * z / k.fy, z};
}

Eigen::Vector3d world_point(const Eigen::Vector3d& x_c, const RobotPose& pose, const RobotGeometry& geometry) {
  const Eigen::Vector3d tilt_axis(pose.x, geometry.tilt_axis_height, pose.z);
  // R is a rotation, so its inverse is its transpose.
  return rotation(pose.phi, pose.theta).transpose() * (x_c + Eigen::Vector3d(0.0, geometry.camera_offset, 0.0)) +
         tilt_axis;
}

RobotPose integrate(const RobotPose& pose, double v, double w, double w_t, double dt) {
  RobotPose next = pose;
  const double dtheta = w * dt;
  // Below this turn the arc formula loses digits to cancellation; the chord is exact to O(dθ²).
  if (std::abs(dtheta) < 1e-9) {
    next.z += v * dt * std::cos(pose.theta + 0.5 * dtheta);
    next.x += v * dt * std::sin(pose.theta + 0.5 * dtheta);
  } else {
    const double r = v / w;
    next.z += r * (std::sin(pose.theta + dtheta) - std::sin(pose.theta));
    next.x += r * (std::cos(pose.theta) - std::cos(pose.theta + dtheta));
  }
  next.theta += dtheta;
  next.phi += w_t * dt;
  return next;
}

}  // namespace facetrack::model

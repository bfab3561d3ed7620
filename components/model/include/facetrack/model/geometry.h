// Geometric model of the robot, its tilt camera and the user's head: equations (1) and (2).
//
// Inputs:  robot pose on the floor (z, x, θ) in m and rad, tilt angle φ (rad, positive up), the
//          robot geometry (tilt-axis height and camera offset δy, m), a head position in world
//          coordinates (x, y, z in m; y is height), and the camera intrinsics f_x, f_y (px) and
//          face width F (m).
// Outputs: the head in the camera frame X_c (m) and the image state X_i = (x_i, y_i, d_x) (px).
//
// Frames (docs/model.md): world x points left, y up, z forward at θ = 0, so θ turns z toward x
// (a positive yaw rate turns left). The camera frame is R(φ, θ) of (2): x_c left, y_c up, z_c along
// the optical axis. The image state is the paper's diffeomorphism, x_i = -f_x x_c / z_c (right is
// positive), y_i = f_y y_c / z_c (up is positive), d_x = f_x F / z_c.
//
// Erratum: the paper prints X_c = R Δ - [δy 0 0]^T. Its own B_c (δy sinφ in row 1, δy in row 3)
// only follows when the optical centre sits δy along the camera's y axis from the tilt axis, so the
// offset here is [0 δy 0]^T. That geometry reproduces B_c and B_i of (3) exactly.
#pragma once

#include <Eigen/Core>

namespace facetrack::model {

struct Intrinsics {
  double fx = 294.0;         // px (Table I)
  double fy = 312.0;         // px (Table I)
  double face_width = 0.15;  // m, F (Table I)
};

struct RobotGeometry {
  double tilt_axis_height = 1.40;  // m above the floor
  double camera_offset = 0.05;     // m, δy: tilt axis to optical centre, along the camera's y axis
};

struct RobotPose {
  double z = 0.0;      // m
  double x = 0.0;      // m
  double theta = 0.0;  // rad
  double phi = 0.0;    // rad, tilt
};

// R(φ, θ) of (2): world (x, y, z) differences into the camera frame.
Eigen::Matrix3d rotation(double phi, double theta);

// X_c of (2), with the offset along y_c (see the erratum above).
Eigen::Vector3d camera_point(const Eigen::Vector3d& head_world, const RobotPose& pose, const RobotGeometry& geometry);

// The diffeomorphism X_c -> X_i. Only meaningful for z_c > 0.
Eigen::Vector3d image_state(const Eigen::Vector3d& x_c, const Intrinsics& intrinsics);

// The inverse of image_state: the head in the camera frame from X_i (d_x > 0), and the camera
// frame back to world coordinates. Together they turn a detection into a world position.
Eigen::Vector3d camera_point_from_image(const Eigen::Vector3d& x_i, const Intrinsics& intrinsics);
Eigen::Vector3d world_point(const Eigen::Vector3d& x_c, const RobotPose& pose, const RobotGeometry& geometry);

// Unicycle and tilt kinematics (1) integrated exactly over dt for constant (v, w, w_t).
RobotPose integrate(const RobotPose& pose, double v, double w, double w_t, double dt);

}  // namespace facetrack::model

// The image-plane model (3) and its error form (5), and the singularity index (10).
//
// Inputs:  X_i = (x_i, y_i, d_x) in px, tilt φ and heading θ in rad, the head velocity
//          V_h = (v_x, v_y, v_z) in m/s in world coordinates, and f_x, f_y (px), F (m), δy (m).
// Outputs: A_i = diag(A_1, A_2, A_1) in 1/s, B_i in px per unit of u = (v m/s, w rad/s, w_t rad/s),
//          C_i in px/s, and SI in px.
//
// Everything the model needs comes from the image: 1/z_c = d_x / (f_x F), so k_x = d_x / F and
// k_y = f_y d_x / (f_x F).
//
// Erratum: the paper prints B_13 = -(k_y x_i δy + x_i y_i) / f_x. Differentiating the projection
// gives -(k_y x_i δy + x_i y_i) / f_y (the same denominator as B_33); that is what is used here.
// Every other entry of (3) matches the geometry (tests/unit/image_model_test.cpp checks all of
// them against central differences).
#pragma once

#include <Eigen/Core>

#include "facetrack/model/geometry.h"

namespace facetrack::model {

struct ImageModelParams {
  Intrinsics intrinsics;
  double camera_offset = 0.05;  // m, δy
};

struct ImageModel {
  Eigen::Vector3d a_diag;  // (A_1, A_2, A_1), 1/s
  Eigen::Matrix3d b;       // B_i
  Eigen::Vector3d c;       // C_i, px/s
};

ImageModel image_model(const Eigen::Vector3d& x_i, double phi, double theta, const Eigen::Vector3d& v_head,
                       const ImageModelParams& params);

// SI = |f_y - (y_i + S d_x) tan φ| with S = f_y δy / (f_x F), equation (10). B_i is singular exactly
// where SI = 0, equation (9); at x_i = 0, det(B_i) is proportional to (SI cos φ)^2.
double singularity_index(const Eigen::Vector3d& x_i, double phi, const ImageModelParams& params);

}  // namespace facetrack::model

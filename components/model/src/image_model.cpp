#include "facetrack/model/image_model.h"

#include <cmath>

namespace facetrack::model {

ImageModel image_model(const Eigen::Vector3d& x_i, double phi, double theta, const Eigen::Vector3d& v_head,
                       const ImageModelParams& params) {
  const double fx = params.intrinsics.fx, fy = params.intrinsics.fy;
  const double face = params.intrinsics.face_width, dy = params.camera_offset;
  const double xi = x_i.x(), yi = x_i.y(), dx = x_i.z();
  const double kx = dx / face;
  const double ky = fy * dx / (fx * face);
  const double sp = std::sin(phi), cp = std::cos(phi);
  const double st = std::sin(theta), ct = std::cos(theta);
  const double vx = v_head.x(), vy = v_head.y(), vz = v_head.z();

  ImageModel m;
  // (R V_h)_3: the head's speed along the optical axis.
  const double along_axis = vx * cp * st + vy * sp + vz * cp * ct;
  const double a1 = -kx / fx * along_axis;
  const double a2 = -ky / fy * along_axis;
  m.a_diag << a1, a2, a1;

  const double g = sp + yi / fy * cp;
  m.b << kx / fx * xi * cp, (xi * xi + fx * fx) / fx * cp - (kx * dy + kx / ky * yi) * sp,
      -(ky * xi * dy + xi * yi) / fy, ky * g, ky / kx * xi * g, -(yi * yi + fy * fy + ky * yi * dy) / fy,
      kx / fx * dx * cp, xi * dx / fx * cp, -(ky * dx * dy + yi * dx) / fy;

  m.c << kx * (vz * st - vx * ct), ky * (vy * cp - vx * sp * st - vz * sp * ct), 0.0;
  return m;
}

double singularity_index(const Eigen::Vector3d& x_i, double phi, const ImageModelParams& params) {
  const Intrinsics& k = params.intrinsics;
  const double s = k.fy * params.camera_offset / (k.fx * k.face_width);
  return std::abs(k.fy - (x_i.y() + s * x_i.z()) * std::tan(phi));
}

}  // namespace facetrack::model

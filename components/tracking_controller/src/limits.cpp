#include "facetrack/tracking_controller/limits.h"

#include <algorithm>
#include <cmath>

namespace facetrack::tracking_controller {
namespace {

struct Constraint {
  Eigen::Vector3d c;
  double lo, hi;
};

// |v|, |w|, |w_t|, both wheels, and a tilt rate that cannot carry φ past its limits in dt.
int constraints(double phi, double dt, const Limits& l, Constraint (&out)[5]) {
  const double h = l.wheel_base / 2.0;
  const double t_lo = std::max(-l.w_t_max, std::min(0.0, (l.tilt_min - phi) / dt));
  const double t_hi = std::min(l.w_t_max, std::max(0.0, (l.tilt_max - phi) / dt));
  out[0] = {{1, 0, 0}, -l.v_max, l.v_max};
  out[1] = {{0, 1, 0}, -l.w_max, l.w_max};
  out[2] = {{0, 0, 1}, t_lo, t_hi};
  out[3] = {{1, -h, 0}, -l.wheel_speed_max, l.wheel_speed_max};
  out[4] = {{1, h, 0}, -l.wheel_speed_max, l.wheel_speed_max};
  return 5;
}

}  // namespace

double feasible_fraction(const Eigen::Vector3d& u0, const Eigen::Vector3d& d, double phi, double dt,
                         const Limits& limits) {
  Constraint cs[5];
  const int n = constraints(phi, dt, limits, cs);
  double s = 1.0;
  for (int i = 0; i < n; ++i) {
    const double a = cs[i].c.dot(u0), b = cs[i].c.dot(d);
    if (b > 0.0) s = std::min(s, (cs[i].hi - a) / b);
    if (b < 0.0) s = std::min(s, (cs[i].lo - a) / b);
  }
  return std::clamp(s, 0.0, 1.0);
}

Eigen::Vector3d limit_scaled(const Eigen::Vector3d& u, double phi, double dt, const Limits& limits) {
  return feasible_fraction(Eigen::Vector3d::Zero(), u, phi, dt, limits) * u;
}

Eigen::Vector3d limit_prioritised(const Eigen::Vector3d& u_centre, const Eigen::Vector3d& u_approach,
                                  double phi, double dt, const Limits& limits) {
  const Eigen::Vector3d centre = limit_scaled(u_centre, phi, dt, limits);
  if ((centre - u_centre).norm() > 0.0) return centre;  // centring alone saturates: no approach
  return centre + feasible_fraction(centre, u_approach, phi, dt, limits) * u_approach;
}

Eigen::Vector3d limit_rate(const Eigen::Vector3d& previous, const Eigen::Vector3d& target, double dt,
                           const Limits& limits) {
  const Eigen::Vector3d delta = target - previous;
  double s = 1.0;
  for (int j = 0; j < 3; ++j) {
    const double max_step = limits.accel[j] * dt;
    if (std::abs(delta[j]) > max_step) s = std::min(s, max_step / std::abs(delta[j]));
  }
  return previous + s * delta;
}

}  // namespace facetrack::tracking_controller

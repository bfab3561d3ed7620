#include "facetrack/tracking_controller/limits.h"

#include <algorithm>
#include <cmath>

namespace facetrack::tracking_controller {
namespace {

struct Constraint {
  Eigen::Vector3d c;
  double limit;  // |c · u| <= limit
};

// The base: |v|, |w| and both wheels. The tilt is another actuator, clamped on its own, so a tilt
// at its stop never holds the base still.
void base_constraints(const Limits& l, Constraint (&out)[4]) {
  const double h = l.wheel_base / 2.0;
  out[0] = {{1, 0, 0}, l.v_max};
  out[1] = {{0, 1, 0}, l.w_max};
  out[2] = {{1, -h, 0}, l.wheel_speed_max};
  out[3] = {{1, h, 0}, l.wheel_speed_max};
}

// The fastest tilt rate toward a stop `room` rad away from which slowing by a·dt per step still
// stops exactly there: rates r + m·a·dt, r + (m-1)·a·dt, ..., r (0 <= r < a·dt) cover room.
// Each step the bound falls by exactly a·dt (the last by r), so reaching a stop never jumps and
// never overshoots.
double braking_rate(double room, double dt, double a) {
  if (room <= 0.0) return 0.0;
  const double step = a * dt;
  const double total = room / dt;  // the sum of the rates still to come
  const double m = std::floor((std::sqrt(1.0 + 8.0 * total / step) - 1.0) / 2.0);
  const double r = (total - step * m * (m + 1.0) / 2.0) / (m + 1.0);
  return r + m * step;
}

// A tilt rate within w_t_max that brakes in time for the tilt limits.
double clamp_tilt(double w_t, double phi, double dt, const Limits& l) {
  const double a = l.accel.z();
  const double lo = -std::min(l.w_t_max, braking_rate(phi - l.tilt_min, dt, a));
  const double hi = std::min(l.w_t_max, braking_rate(l.tilt_max - phi, dt, a));
  return std::clamp(w_t, lo, hi);
}

Eigen::Vector3d base_of(const Eigen::Vector3d& u) { return {u.x(), u.y(), 0.0}; }

}  // namespace

double feasible_fraction(const Eigen::Vector3d& u0, const Eigen::Vector3d& d, double /*phi*/, double /*dt*/,
                         const Limits& limits) {
  Constraint cs[4];
  base_constraints(limits, cs);
  double s = 1.0;
  for (const Constraint& k : cs) {
    const double a = k.c.dot(u0), b = k.c.dot(d);
    if (b > 0.0) s = std::min(s, (k.limit - a) / b);
    if (b < 0.0) s = std::min(s, (-k.limit - a) / b);
  }
  return std::clamp(s, 0.0, 1.0);
}

Eigen::Vector3d limit_scaled(const Eigen::Vector3d& u, double phi, double dt, const Limits& limits) {
  Eigen::Vector3d out = feasible_fraction(Eigen::Vector3d::Zero(), base_of(u), phi, dt, limits) * base_of(u);
  out.z() = clamp_tilt(u.z(), phi, dt, limits);
  return out;
}

Eigen::Vector3d limit_prioritised(const Eigen::Vector3d& u_centre, const Eigen::Vector3d& u_approach, double phi,
                                  double dt, const Limits& limits) {
  const Eigen::Vector3d centre = base_of(u_centre), approach = base_of(u_approach);
  const double beta = feasible_fraction(Eigen::Vector3d::Zero(), centre, phi, dt, limits);
  // Centring alone saturates: scale it, no approach. Otherwise as much approach as fits.
  const double alpha = beta < 1.0 ? 0.0 : feasible_fraction(centre, approach, phi, dt, limits);
  Eigen::Vector3d out = beta * centre + alpha * approach;
  out.z() = clamp_tilt(beta * u_centre.z() + alpha * u_approach.z(), phi, dt, limits);
  return out;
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

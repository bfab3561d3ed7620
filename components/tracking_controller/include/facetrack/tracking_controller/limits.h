// Command limits: speed, wheel speed, tilt rate, tilt angle and acceleration.
//
// Inputs:  commands u = (v m/s, w rad/s, w_t rad/s), the tilt φ (rad) and the step dt (s).
// Outputs: commands inside every limit.
//
// Saturation keeps centring (x_e, y_e) ahead of approach (d_e): the law's command splits as
// u = u_c + u_a, with B_i u_c giving only the x/y error rates and B_i u_a only the d rate. The
// approach part is cut first, u = u_c + α u_a with the largest feasible α in [0, 1], and only when
// u_c alone is infeasible is u_c scaled. A single scale factor would slow centring for the sake of
// distance. The tilt is a separate actuator: its rate and angle limits clamp w_t alone, so a tilt
// at its stop never holds the base still. The acceleration limit moves u toward its target along a straight line, at
// most a_j dt per channel, so a switch between laws never jumps.
#pragma once

#include <Eigen/Core>

#include "facetrack/runtime/config_schema.h"

namespace facetrack::tracking_controller {

struct Limits {
  double v_max = 0.5;                    // m/s, forward speed
  double w_max = 1.5;                    // rad/s, yaw rate
  double w_t_max = 0.9;                  // rad/s, tilt rate: at most quantizer tilt_rate_max - tilt_step
  double wheel_speed_max = 0.5;          // m/s, each wheel: |v ± D w / 2|
  double wheel_base = 0.40;              // m, D
  double tilt_min = -0.6;                // rad
  double tilt_max = 1.2;                 // rad
  Eigen::Vector3d accel{1.0, 3.0, 3.0};  // (m/s², rad/s², rad/s²)
};

inline void declare(config::Fields& f, Limits& c) {
  f.field("v_max", c.v_max, "m/s", config::positive(), "at most quantizer wheel_speed_max - wheel_step");
  f.field("w_max", c.w_max, "rad/s", config::positive(), "");
  f.field("w_t_max", c.w_t_max, "rad/s", config::positive(), "at most quantizer tilt_rate_max - tilt_step");
  f.field("tilt_min", c.tilt_min, "rad", config::in_range(-M_PI / 2, 0.0),
          "the tilt mechanism's range; the driver holds it too");
  f.field("tilt_max", c.tilt_max, "rad", config::in_range(0.0, M_PI / 2), "");
  f.field("accel", c.accel, "m/s², rad/s², rad/s²", config::positive(), "no command changes faster");
}

// The largest s in [0, 1] with the base part (v, w) of u0 + s d inside the base limits, given u0
// inside them.
double feasible_fraction(const Eigen::Vector3d& u0, const Eigen::Vector3d& d, double phi, double dt,
                         const Limits& limits);

// Centring first, then as much approach as fits (see above).
Eigen::Vector3d limit_prioritised(const Eigen::Vector3d& u_centre, const Eigen::Vector3d& u_approach, double phi,
                                  double dt, const Limits& limits);

// The base part scaled into the base limits and the tilt clamped (for PID and search commands).
Eigen::Vector3d limit_scaled(const Eigen::Vector3d& u, double phi, double dt, const Limits& limits);

// At most accel_j dt change per channel, along the line from previous to target.
Eigen::Vector3d limit_rate(const Eigen::Vector3d& previous, const Eigen::Vector3d& target, double dt,
                           const Limits& limits);

}  // namespace facetrack::tracking_controller

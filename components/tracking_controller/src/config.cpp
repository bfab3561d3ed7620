#include "facetrack/tracking_controller/config.h"

#include <cmath>

namespace facetrack::tracking_controller {

using config::in_range;
using config::non_negative;
using config::positive;

void declare(config::Fields& f, Limits& c) {
  f.field("v_max", c.v_max, "m/s", positive(), "at most quantizer wheel_speed_max - wheel_step");
  f.field("w_max", c.w_max, "rad/s", positive(), "");
  f.field("w_t_max", c.w_t_max, "rad/s", positive(), "at most quantizer tilt_rate_max - tilt_step");
  f.field("tilt_min", c.tilt_min, "rad", in_range(-M_PI / 2, 0.0),
          "the tilt mechanism's range; the driver holds it too");
  f.field("tilt_max", c.tilt_max, "rad", in_range(0.0, M_PI / 2), "");
  f.field("accel", c.accel, "m/s², rad/s², rad/s²", positive(), "no command changes faster");
}

void declare(config::Fields& f, PidGains& c) {
  f.field("kp", c.kp, "rad/s/px, rad/s/px, m/s/px", non_negative(), "(20)'s rates at φ = 0");
  f.field("ki", c.ki, "per px·s", non_negative(), "");
  f.field("kd", c.kd, "per px/s", non_negative(), "");
  f.field("integral_limit", c.integral_limit, "px·s", positive(), "anti-windup");
}

void declare(config::Fields& f, LostFace& c) {
  f.field("hold_time", c.hold_time, "s", non_negative(), "coasting on the model after the face is lost (HOLD)");
  f.field("search_time", c.search_time, "s", non_negative(),
          "turning toward where it was last seen (SEARCH), then STOPPED");
  f.field("search_w", c.search_w, "rad/s", non_negative(), "");
  f.field("search_w_t", c.search_w_t, "rad/s", non_negative(), "");
}

void declare(config::Fields& f, EstimatorConfig& c) {
  f.field("process_noise", c.process_noise, "m²/s³", positive(), "a walker at near-constant velocity");
  f.field("pixel_noise", c.pixel_noise, "px", positive(), "measurement noise of x_i, y_i, d_x");
  f.field("max_gap", c.max_gap, "s", positive(), "without a face before the filter restarts");
}

void declare(config::Fields& f, TrackingControllerConfig& c) {
  f.field("desired", c.desired, "px", {}, "X_f = (x̄_i, ȳ_i, d̄_x) (Table I)");
  if (f.reading() && !(c.desired.z() > 0.0)) f.fail("desired", "the desired face width d_x (third value) must be > 0");
  f.field("rho", c.rho, "", positive(), "(ρ_1, ρ_2, ρ_3) (Table I)");
  f.field("beta", c.beta, "", positive(), "(β_1, β_2, β_3) (Table I); ρβ are the decay rates of (20)");
  f.option("velocity_source", c.velocity_source,
           {{"zero", VelocitySource::Zero}, {"estimate", VelocitySource::Estimate}, {"truth", VelocitySource::Truth}},
           "zero: law (22) | estimate: law (11) with the online V_h | truth: law (11) with the simulator's V_h");
  f.field("si_threshold", c.si_threshold, "px", non_negative(), "below it the PID fallback takes over");
  f.field("si_hysteresis", c.si_hysteresis, "px", non_negative(), "back to law (11) above si_threshold + this");
  f.field("interpolate_capture_time", c.interpolate_capture_time, "", {},
          "the model is evaluated with the pose at the frame's capture time");
  f.section("limits", c.limits, "every command stays inside these");
  f.section("pid", c.pid, "gains for (x_e -> w, y_e -> w_t, d_e -> v)");
  f.section("lost_face", c.lost, "");
  f.section("estimator", c.estimator, "constant-velocity Kalman filter on the head's world position");
}

}  // namespace facetrack::tracking_controller

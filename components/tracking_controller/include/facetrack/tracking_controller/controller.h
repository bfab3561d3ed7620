// The visual tracking controller's DDS-free core.
//
// Inputs:  one face measurement X_i = (x_i, y_i, d_x) in px (paper's signs: right and up are
//          positive) with its capture time (ns), the robot pose and tilt at that capture time
//          (odometry z, x in m; θ, φ in rad), and the simulator's true head velocity (m/s, world)
//          when velocity_source is truth.
// Outputs: u = (v m/s, w rad/s, w_t rad/s), X_e = X_f - X_i in px (4), B_i of (3), SI in px (10),
//          the V_h used (m/s) with its 1σ, and the mode that says which law produced u.
//
// Law (11): u = B_i^-1 (K X_e - A_i X_f - C_i) with K = diag(ρ_j β_j + A_j), which makes each
// error decay as exp(-ρ_j β_j t) (20). V_h comes from config: zero gives law (22); estimate feeds
// HeadVelocityEstimator's V_h into A_i and C_i; truth uses the simulator's.
//
// Modes: TRACKING (law (11)); PID_FALLBACK below si_threshold, back to TRACKING above
// si_threshold + si_hysteresis; HOLD for hold_time after the face is lost, coasting on the model
// (3) with the last command and V_h; SEARCH for search_time, turning and tilting toward where the
// face was last seen; STOPPED after that, until a face comes back. NO_FACE before the first face,
// INVALID_INPUT for a non-finite or impossible measurement (dropped). Every command is inside
// Limits, and changes by at most accel · dt per step, so no switch jumps.
#pragma once

#include <Eigen/Core>

#include "facetrack/runtime/config_schema.h"

#include <cstdint>

#include "facetrack/model/image_model.h"
#include "facetrack/tracking_controller/estimator.h"
#include "facetrack/tracking_controller/limits.h"

namespace facetrack::tracking_controller {

// Values match facetrack::msg::ControllerMode (static_asserts in the adapter).
enum class Mode {
  Starting = 0,
  Tracking = 1,
  PidFallback = 2,
  Hold = 3,
  Search = 4,
  Stopped = 5,
  NoFace = 6,
  InvalidInput = 7,
};

enum class VelocitySource {
  Zero,      // law (22): V_h taken as zero, as in the paper's experiment (21)
  Estimate,  // law (11) with the online estimate
  Truth,     // law (11) with the simulator's true V_h (comparison only; sim runs)
};

// PID on X_e near the singular surface, where B_i cannot be inverted safely. Signs: w follows
// x_e, w_t opposes y_e, v follows d_e; gains are for (x_e → w, y_e → w_t, d_e → v).
struct PidGains {
  Eigen::Vector3d kp{0.4 / 294.0, 1.5 / 312.0, 0.2 / 36.0};  // the decay rates of (20) at φ = 0
  Eigen::Vector3d ki{0.0, 0.0, 0.0};
  Eigen::Vector3d kd{0.0, 0.0, 0.0};
  double integral_limit = 100.0;  // px·s, anti-windup
};

inline void declare(config::Fields& f, PidGains& c) {
  f.field("kp", c.kp, "rad/s/px, rad/s/px, m/s/px", config::non_negative(), "(20)'s rates at φ = 0");
  f.field("ki", c.ki, "per px·s", config::non_negative(), "");
  f.field("kd", c.kd, "per px/s", config::non_negative(), "");
  f.field("integral_limit", c.integral_limit, "px·s", config::positive(), "anti-windup");
}

struct LostFace {
  double hold_time = 1.0;    // s of coasting after the face is lost
  double search_time = 8.0;  // s of searching after that
  double search_w = 0.3;     // rad/s, turning toward the side the face was last seen
  double search_w_t = 0.1;   // rad/s, tilting toward where it was last seen
  // px: where the face is expected (its last measured position carried on at its last image
  // velocity) must be this far off centre for SEARCH to turn (or tilt) toward it; a face lost
  // near the centre, as behind an occlusion, is waited for instead.
  double search_deadband = 10.0;
};

inline void declare(config::Fields& f, LostFace& c) {
  f.field("hold_time", c.hold_time, "s", config::non_negative(), "coasting on the model after the face is lost (HOLD)");
  f.field("search_time", c.search_time, "s", config::non_negative(),
          "turning toward where it was last seen (SEARCH), then STOPPED");
  f.field("search_w", c.search_w, "rad/s", config::non_negative(), "");
  f.field("search_w_t", c.search_w_t, "rad/s", config::non_negative(), "");
  f.field("search_deadband", c.search_deadband, "px", config::non_negative(),
          "SEARCH turns (tilts) only toward a face expected this far off centre: its last measured position "
          "carried on at its last image velocity");
}

// Where a real face can be: its centre inside the image (give or take half its width), at 0.1 to
// 30 m from the camera. An observation outside is dropped as INVALID_INPUT. Not keys: the image
// comes from the deployment's camera.
struct ImageBounds {
  double width = 320.0, height = 240.0;   // px
  double cx = 160.0, cy = 120.0;          // px, the principal point
  double nearest = 0.1, farthest = 30.0;  // m
};

struct TrackingControllerConfig {
  model::ImageModelParams model;            // f_x, f_y (px), F (m), δy (m)
  model::RobotGeometry geometry;            // for the estimator's world positions
  Eigen::Vector3d desired{0.0, 0.0, 40.0};  // px, X_f (Table I)
  Eigen::Vector3d rho{0.1, 0.25, 0.05};     // (ρ_1, ρ_2, ρ_3), Table I
  Eigen::Vector3d beta{4.0, 6.0, 4.0};      // (β_1, β_2, β_3), Table I
  VelocitySource velocity_source = VelocitySource::Zero;
  double si_threshold = 30.0;   // px
  double si_hysteresis = 20.0;  // px
  double period = 1.0 / 30.0;   // s, the camera period (first step's dt)
  // Real time: an observation captured longer ago than this, or stamped further ahead of the
  // controller's clock than max_observation_lead (clock skew between hosts), is refused.
  double max_observation_age = 0.5;   // s
  double max_observation_lead = 0.1;  // s
  // Real time: a RobotState must have come within this. Without one, the pose is unknown (the
  // driver is stalled or gone): the command is zero, at once, until a fresh one comes.
  double max_state_age = 0.25;  // s
  // The adapter evaluates the model with the pose at the frame's capture time (from the
  // RobotState history) instead of the latest pose.
  bool interpolate_capture_time = true;
  ImageBounds image;
  Limits limits;
  PidGains pid;
  LostFace lost;
  EstimatorConfig estimator;
};

inline void declare(config::Fields& f, TrackingControllerConfig& c) {
  f.field("desired", c.desired, "px", {}, "X_f = (x̄_i, ȳ_i, d̄_x) (Table I)");
  if (f.reading() && !(c.desired.z() > 0.0)) f.fail("desired", "the desired face width d_x (third value) must be > 0");
  f.field("rho", c.rho, "", config::positive(), "(ρ_1, ρ_2, ρ_3) (Table I)");
  f.field("beta", c.beta, "", config::positive(), "(β_1, β_2, β_3) (Table I); ρβ are the decay rates of (20)");
  f.option("velocity_source", c.velocity_source,
           {{"zero", VelocitySource::Zero}, {"estimate", VelocitySource::Estimate}, {"truth", VelocitySource::Truth}},
           "zero: law (22) | estimate: law (11) with the online V_h | truth: law (11) with the simulator's V_h");
  f.field("si_threshold", c.si_threshold, "px", config::non_negative(), "below it the PID fallback takes over");
  f.field("si_hysteresis", c.si_hysteresis, "px", config::non_negative(), "back to law (11) above si_threshold + this");
  f.field("interpolate_capture_time", c.interpolate_capture_time, "", {},
          "the model is evaluated with the pose at the frame's capture time");
  f.field("max_observation_age", c.max_observation_age, "s", config::positive(),
          "real time: an observation captured longer ago is refused (INVALID_INPUT)");
  f.field("max_observation_lead", c.max_observation_lead, "s", config::non_negative(),
          "real time: an observation stamped further in the future (clock skew) is refused");
  f.field("max_state_age", c.max_state_age, "s", config::positive(),
          "real time: with no RobotState for this long the pose is unknown: zero command, at once, DEGRADED");
  f.section("limits", c.limits, "every command stays inside these");
  f.section("pid", c.pid, "gains for (x_e -> w, y_e -> w_t, d_e -> v)");
  f.section("lost_face", c.lost, "");
  f.section("estimator", c.estimator, "constant-velocity Kalman filter on the head's world position");
}

struct ControllerInput {
  std::int64_t stamp_ns = 0;  // capture time
  bool detected = false;
  Eigen::Vector3d x_i = Eigen::Vector3d::Zero();     // px
  model::RobotPose pose;                             // odometry and tilt at capture time
  Eigen::Vector3d v_head = Eigen::Vector3d::Zero();  // m/s, world: truth (velocity_source truth)
  // When it reached the controller, on the stamp's clock; 0: not checked (lockstep, where
  // stamps are run time).
  std::int64_t received_ns = 0;
};

struct ControllerOutput {
  Eigen::Vector3d u = Eigen::Vector3d::Zero();
  Eigen::Vector3d x_e = Eigen::Vector3d::Zero();
  Eigen::Matrix3d b = Eigen::Matrix3d::Zero();
  double si = 0.0;
  Mode mode = Mode::Starting;
  Eigen::Vector3d v_head = Eigen::Vector3d::Zero();      // m/s, the V_h used
  Eigen::Vector3d v_head_std = Eigen::Vector3d::Zero();  // m/s, 1σ (estimate only)
};

// Seconds from `from` to `to`: stamps from the wire, any two, however far apart, without the
// signed overflow of subtracting them (fuzzing found one); exact wherever the difference fits.
inline double seconds_between(std::int64_t from, std::int64_t to) {
  std::int64_t d = 0;
  if (__builtin_sub_overflow(to, from, &d)) return (static_cast<double>(to) - static_cast<double>(from)) * 1e-9;
  return static_cast<double>(d) * 1e-9;
}

class TrackingController {
 public:
  explicit TrackingController(const TrackingControllerConfig& config);
  // One control step. Allocates nothing.
  ControllerOutput step(const ControllerInput& in);
  // The robot was stopped outside the law (no fresh state): the next command ramps up from zero,
  // and the PID starts afresh.
  void halt();
  const TrackingControllerConfig& config() const { return config_; }

 private:
  // Law (11) on X_i, centring ahead of approach under saturation; false when B_i is not invertible.
  bool law(const Eigen::Vector3d& x_i, const model::RobotPose& pose, const Eigen::Vector3d& v_head, double dt,
           ControllerOutput& out) const;
  Eigen::Vector3d pid(const Eigen::Vector3d& x_e, double dt);
  // A measurement a face could give (ImageBounds).
  bool plausible(const Eigen::Vector3d& x_i) const;

  TrackingControllerConfig config_;
  Eigen::Vector3d rates_;  // ρ_j β_j, 1/s
  HeadVelocityEstimator estimator_;
  Eigen::Vector3d u_prev_ = Eigen::Vector3d::Zero();
  std::int64_t last_stamp_ns_ = 0;
  bool stepped_ = false;
  bool pid_active_ = false;
  Eigen::Vector3d pid_integral_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d pid_prev_error_ = Eigen::Vector3d::Zero();
  bool seen_ = false;
  std::int64_t last_seen_ns_ = 0;
  Eigen::Vector3d last_x_i_ = Eigen::Vector3d::Zero();        // measured, then predicted while holding
  Eigen::Vector3d measured_x_i_ = Eigen::Vector3d::Zero();    // the last measurement
  Eigen::Vector3d image_velocity_ = Eigen::Vector3d::Zero();  // px/s, between the last two measurements
  bool consecutive_ = false;                                  // the previous step measured a face
};

}  // namespace facetrack::tracking_controller

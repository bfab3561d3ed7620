// The simulated person: standing still, or walking the paper's scenario (19).
//
// Inputs:  time t in s.   Outputs: head position (m, world x left, y up, z forward) and velocity.
//
// Waypoints: straight segments between timed points.
// Scenario (19): V_h = speed (sin θ_i, 0, cos θ_i) with θ_i = θ_{i-1} + turn, θ_0 = 0, one step
// of `step_period` s each. The paper leaves the step period open; the default 1 s gives a circle of
// radius speed / (turn / period) = 0.1 / (5π/180) ≈ 1.15 m walked in 72 s.
#pragma once

#include <Eigen/Core>

#include <vector>

namespace facetrack::camera_face_detector {

enum class PersonMotion { Static, Circle, Waypoints };

// A waypoint: at time t (s) the head is at (x, y, z) (m); straight lines at constant speed between.
struct Waypoint {
  double t, x, y, z;
};

struct PersonConfig {
  PersonMotion motion = PersonMotion::Static;
  Eigen::Vector3d start{0.2, 1.6, 1.5};                         // m: 20 cm to the side, 1.6 m tall, 1.5 m ahead
  double speed = 0.1;                                           // m/s (10 cm/s in (19))
  double turn_per_step = 5.0 * 3.14159265358979323846 / 180.0;  // rad
  double step_period = 1.0;                                     // s
  std::vector<Waypoint> waypoints;  // Waypoints: sorted by t; still before the first, after the last
};

struct PersonSample {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  double heading = 0.0;
};

// Evaluated in closed form at any t, so every process that asks gets bit-identical answers.
PersonSample person_at(const PersonConfig& config, double t);

}  // namespace facetrack::camera_face_detector

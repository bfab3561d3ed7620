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

#include "facetrack/runtime/config_schema.h"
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

inline void declare(config::Fields& f, PersonConfig& c) {
  f.option("motion", c.motion,
           {{"static", PersonMotion::Static}, {"circle", PersonMotion::Circle}, {"waypoints", PersonMotion::Waypoints}},
           "static | circle (the paper's scenario (19)) | waypoints");
  std::vector<std::vector<double>> rows;
  for (const auto& w : c.waypoints) rows.push_back({w.t, w.x, w.y, w.z});
  f.rows(config::Key{"waypoints", "s, m, m, m", {}, "[t, x, y, z] rows, times increasing"}, rows, 4);
  if (f.reading()) {
    c.waypoints.clear();
    for (const auto& row : rows) {
      if (!c.waypoints.empty() && !(row[0] > c.waypoints.back().t)) f.fail("waypoints", "times must increase");
      c.waypoints.push_back({row[0], row[1], row[2], row[3]});
    }
    if (c.motion == PersonMotion::Waypoints && c.waypoints.empty())
      f.fail("waypoints", "motion waypoints needs at least one waypoint [t, x, y, z]");
  }
  f.field("start", c.start, "m", {}, "x (left), y (height), z (ahead) in the world frame");
  f.field("speed", c.speed, "m/s", config::non_negative(), "circle only (10 cm/s in (19))");
  f.field("turn_per_step", c.turn_per_step, "rad", config::in_range(-3.14159265358979323846, 3.14159265358979323846),
          "per step, circle only (5° in (19))");
  f.field("step_period", c.step_period, "s", config::positive(), "per step of (19), circle only");
}

struct PersonSample {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  double heading = 0.0;
};

// Evaluated in closed form at any t, so every process that asks gets bit-identical answers.
PersonSample person_at(const PersonConfig& config, double t);

}  // namespace facetrack::camera_face_detector

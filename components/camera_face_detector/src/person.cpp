#include "facetrack/camera_face_detector/person.h"

#include <cmath>

namespace facetrack::camera_face_detector {

PersonSample person_at(const PersonConfig& config, double t) {
  PersonSample s;
  s.position = config.start;
  if (config.motion == PersonMotion::Waypoints && !config.waypoints.empty()) {
    const auto& w = config.waypoints;
    auto at = [](const Waypoint& p) { return Eigen::Vector3d(p.x, p.y, p.z); };
    if (t <= w.front().t) {
      s.position = at(w.front());
      return s;
    }
    for (std::size_t i = 1; i < w.size(); ++i) {
      if (t < w[i].t) {
        const Eigen::Vector3d a = at(w[i - 1]), b = at(w[i]);
        s.velocity = (b - a) / (w[i].t - w[i - 1].t);
        s.position = a + s.velocity * (t - w[i - 1].t);
        s.heading = std::atan2(s.velocity.x(), s.velocity.z());
        return s;
      }
    }
    s.position = at(w.back());
    return s;
  }
  if (config.motion == PersonMotion::Static || t <= 0.0) {
    if (config.motion == PersonMotion::Circle) s.velocity << 0.0, 0.0, config.speed;
    return s;
  }
  // Whole steps, then the partial one. Each step i walks speed * period along heading i * turn.
  const auto steps = static_cast<long>(std::floor(t / config.step_period));
  const double a = config.turn_per_step;
  for (long i = 0; i < steps; ++i) {
    const double h = static_cast<double>(i) * a;
    s.position.x() += config.speed * config.step_period * std::sin(h);
    s.position.z() += config.speed * config.step_period * std::cos(h);
  }
  const double h = static_cast<double>(steps) * a;
  const double rest = t - static_cast<double>(steps) * config.step_period;
  s.position.x() += config.speed * rest * std::sin(h);
  s.position.z() += config.speed * rest * std::cos(h);
  s.velocity << config.speed * std::sin(h), 0.0, config.speed * std::cos(h);
  s.heading = h;
  return s;
}

}  // namespace facetrack::camera_face_detector

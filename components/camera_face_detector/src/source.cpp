#include "facetrack/camera_face_detector/source.h"

namespace facetrack::camera_face_detector {

Eigen::Vector3d image_state_from_box(const CameraModel& cam, double left, double top, double width, double /*height*/) {
  const double u = left + width / 2.0;
  const double v = top + width / 2.0;
  return {u - cam.cx, cam.cy - v, width};
}

SimProjectionSource::SimProjectionSource(const CameraModel& camera, const model::RobotGeometry& geometry,
                                         const PersonConfig& person, double pixel_noise, std::uint64_t seed)
    : camera_(camera), geometry_(geometry), person_(person), pixel_noise_(pixel_noise), rng_(seed) {}

PersonSample SimProjectionSource::person(std::int64_t stamp_ns) const {
  return person_at(person_, static_cast<double>(stamp_ns) * 1e-9);
}

FaceMeasurement SimProjectionSource::observe(std::int64_t stamp_ns, const model::RobotPose& pose) {
  FaceMeasurement m;
  const Eigen::Vector3d xc = model::camera_point(person(stamp_ns).position, pose, geometry_);
  // Closer than 5 cm the pinhole model means nothing; behind the camera there is no image.
  if (xc.z() < 0.05) return m;
  Eigen::Vector3d xi = model::image_state(xc, camera_.intrinsics);
  if (pixel_noise_ > 0.0) {
    xi.x() += pixel_noise_ * noise_(rng_);
    xi.y() += pixel_noise_ * noise_(rng_);
    xi.z() += pixel_noise_ * noise_(rng_);
  }
  const double u = camera_.cx + xi.x(), v = camera_.cy - xi.y();
  // The face must be in the frame, as a real detector would need.
  if (u < 0.0 || u >= camera_.width || v < 0.0 || v >= camera_.height || xi.z() <= 1.0) return m;
  m.detected = true;
  m.x_i = xi;
  m.width = m.height = xi.z();
  m.left = u - xi.z() / 2.0;
  m.top = v - xi.z() / 2.0;
  m.confidence = 1.0;
  m.track_id = 1;
  m.face_count = 1;
  return m;
}

}  // namespace facetrack::camera_face_detector

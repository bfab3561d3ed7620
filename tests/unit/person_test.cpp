// The simulated person: static, or the circle of scenario (19).
#include <gtest/gtest.h>

#include <cmath>

#include "facetrack/camera_face_detector/person.h"
#include "facetrack/camera_face_detector/source.h"

namespace cf = facetrack::camera_face_detector;

namespace {

TEST(Person, StaticStandsStill) {
  cf::PersonConfig c;
  const cf::PersonSample s = cf::person_at(c, 12.3);
  EXPECT_EQ(s.position, c.start);
  EXPECT_EQ(s.velocity, Eigen::Vector3d::Zero());
}

TEST(Person, CircleFollowsScenario19) {
  cf::PersonConfig c;
  c.motion = cf::PersonMotion::Circle;
  // Step i walks at 10 cm/s along heading 5° * i: V_h = 0.1 (sin θ_i, 0, cos θ_i).
  for (int i : {0, 1, 7, 71}) {
    const cf::PersonSample s = cf::person_at(c, i + 0.5);
    const double th = i * 5.0 * M_PI / 180.0;
    EXPECT_NEAR(s.velocity.x(), 0.1 * std::sin(th), 1e-12);
    EXPECT_NEAR(s.velocity.y(), 0.0, 1e-12);
    EXPECT_NEAR(s.velocity.z(), 0.1 * std::cos(th), 1e-12);
    EXPECT_NEAR(s.velocity.norm(), 0.1, 1e-12);
  }
  // 72 steps of 5° close the polygon: back at the start after 72 s.
  const cf::PersonSample back = cf::person_at(c, 72.0);
  EXPECT_NEAR((back.position - c.start).norm(), 0.0, 1e-9);
  // Position is the integral of velocity.
  const double t = 10.25, h = 1e-6;
  const Eigen::Vector3d v = (cf::person_at(c, t + h).position - cf::person_at(c, t - h).position) / (2 * h);
  EXPECT_TRUE(v.isApprox(cf::person_at(c, t).velocity, 1e-6));
}

TEST(SimProjection, BoxAndImageStateAgree) {
  cf::CameraModel cam;
  cf::PersonConfig person;
  cf::SimProjectionSource src(cam, {}, person, 0.0, 1);
  const cf::FaceMeasurement m = src.observe(0, {});
  ASSERT_TRUE(m.detected);
  const Eigen::Vector3d from_box = cf::image_state_from_box(cam, m.left, m.top, m.width, m.height);
  EXPECT_TRUE(from_box.isApprox(m.x_i, 1e-12));
}

TEST(SimProjection, FaceBehindOrOutsideTheFrameIsNotDetected) {
  cf::CameraModel cam;
  cf::PersonConfig person;
  person.start << 0.0, 1.6, -1.0;  // behind the robot
  EXPECT_FALSE(cf::SimProjectionSource(cam, {}, person, 0.0, 1).observe(0, {}).detected);
  person.start << 3.0, 1.6, 1.0;  // far to the left, outside the field of view
  EXPECT_FALSE(cf::SimProjectionSource(cam, {}, person, 0.0, 1).observe(0, {}).detected);
}

}  // namespace

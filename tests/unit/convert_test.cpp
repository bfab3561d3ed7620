// Each component's message conversions, both ways: what a core produces survives its message
// unchanged, and the next component reads from the message what the previous one meant.
#include <gtest/gtest.h>

#include <random>

#include "facetrack/base_tilt_driver/convert.h"
#include "facetrack/camera_face_detector/convert.h"
#include "facetrack/quantizer_robust_law/convert.h"
#include "facetrack/tracking_controller/convert.h"

namespace bd = facetrack::base_tilt_driver;
namespace cf = facetrack::camera_face_detector;
namespace q = facetrack::quantizer_robust_law;
namespace tc = facetrack::tracking_controller;

namespace {

class Convert : public ::testing::TestWithParam<std::uint64_t> {
 protected:
  double any() { return dist_(rng_); }
  Eigen::Vector3d any3() { return {any(), any(), any()}; }
  std::mt19937_64 rng_{GetParam()};
  std::uniform_real_distribution<double> dist_{-100.0, 100.0};
};

TEST_P(Convert, FaceMeasurementRoundTripsThroughFaceObservation) {
  cf::FaceMeasurement m;
  m.detected = true;
  m.x_i = any3();
  m.left = any(), m.top = any(), m.width = any(), m.height = any(), m.confidence = any();
  m.track_id = 7;
  m.face_count = 3;
  const cf::FaceMeasurement back = cf::to_core(cf::to_msg(m, 11, 5));
  EXPECT_EQ(back.x_i, m.x_i);
  EXPECT_EQ(back.left, m.left);
  EXPECT_EQ(back.top, m.top);
  EXPECT_EQ(back.width, m.width);
  EXPECT_EQ(back.height, m.height);
  EXPECT_EQ(back.confidence, m.confidence);
  EXPECT_EQ(back.track_id, 7);
  EXPECT_EQ(back.face_count, 3u);
  // The controller reads the same X_i and capture time.
  const tc::ControllerInput in = tc::to_core(cf::to_msg(m, 11, 5), {});
  EXPECT_EQ(in.x_i, m.x_i);
  EXPECT_EQ(in.stamp_ns, 11);
  EXPECT_TRUE(in.detected);
}

TEST_P(Convert, ControllerOutputRoundTripsThroughTrackingCommand) {
  tc::ControllerOutput out;
  out.u = any3();
  out.x_e = any3();
  out.b = Eigen::Matrix3d::Random();
  out.si = any();
  out.mode = tc::Mode::Hold;
  out.v_head = any3();
  out.v_head_std = any3();
  const auto msg = tc::to_msg(out, 3, 4, 99);
  const tc::ControllerOutput back = tc::to_core(msg);
  EXPECT_EQ(back.u, out.u);
  EXPECT_EQ(back.x_e, out.x_e);
  EXPECT_EQ(back.b, out.b);
  EXPECT_EQ(back.si, out.si);
  EXPECT_EQ(back.mode, out.mode);
  EXPECT_EQ(back.v_head, out.v_head);
  EXPECT_EQ(back.v_head_std, out.v_head_std);
  EXPECT_EQ(msg.compute_ns(), 99);
  // The quantizer reads the same u, B_i (row-major) and X_e.
  const q::QuantizerInput in = q::to_core(msg);
  EXPECT_EQ(in.u, out.u);
  EXPECT_EQ(in.b, out.b);
  EXPECT_EQ(in.x_e, out.x_e);
}

TEST_P(Convert, QuantizerOutputRoundTripsThroughWheelCommand) {
  q::QuantizerOutput out;
  out.v_left = any(), out.v_right = any(), out.w_t = any();
  out.left_steps = 3, out.right_steps = -4, out.tilt_steps = 5;
  out.v_left_ideal = any(), out.v_right_ideal = any(), out.w_t_ideal = any();
  out.delta_f_before = any(), out.delta_f_after = any(), out.lyapunov = any();
  out.robust_branches = q::kBranchLeft | q::kBranchTilt;
  out.reason = q::Reason::Clamped;
  const auto msg = q::to_msg(out, 1, 2);
  const q::QuantizerOutput back = q::to_core(msg);
  EXPECT_EQ(back.v_left, out.v_left);
  EXPECT_EQ(back.v_right, out.v_right);
  EXPECT_EQ(back.w_t, out.w_t);
  EXPECT_EQ(back.left_steps, 3);
  EXPECT_EQ(back.right_steps, -4);
  EXPECT_EQ(back.tilt_steps, 5);
  EXPECT_EQ(back.v_left_ideal, out.v_left_ideal);
  EXPECT_EQ(back.v_right_ideal, out.v_right_ideal);
  EXPECT_EQ(back.w_t_ideal, out.w_t_ideal);
  EXPECT_EQ(back.delta_f_before, out.delta_f_before);
  EXPECT_EQ(back.delta_f_after, out.delta_f_after);
  EXPECT_EQ(back.lyapunov, out.lyapunov);
  EXPECT_EQ(back.robust_branches, out.robust_branches);
  EXPECT_EQ(back.reason, q::Reason::Clamped);
  // The driver reads the same speeds.
  const bd::WheelSpeeds s = bd::to_core(msg);
  EXPECT_EQ(s.v_left, out.v_left);
  EXPECT_EQ(s.v_right, out.v_right);
  EXPECT_EQ(s.w_t, out.w_t);
}

TEST_P(Convert, HardwareStateRoundTripsThroughRobotState) {
  bd::HardwareState hw;
  hw.pose = {any(), any(), any(), any()};
  hw.measured = {any(), any(), any()};
  const auto msg = bd::to_msg(hw, 0.4, bd::DriverStatus::WatchdogStop, 5, 6, 7);
  const bd::HardwareState back = bd::to_core(msg);
  EXPECT_EQ(back.pose.z, hw.pose.z);
  EXPECT_EQ(back.pose.x, hw.pose.x);
  EXPECT_EQ(back.pose.theta, hw.pose.theta);
  EXPECT_EQ(back.pose.phi, hw.pose.phi);
  EXPECT_EQ(back.measured.v_left, hw.measured.v_left);
  EXPECT_EQ(back.measured.v_right, hw.measured.v_right);
  EXPECT_EQ(back.measured.w_t, hw.measured.w_t);
  EXPECT_EQ(msg.v(), (hw.measured.v_left + hw.measured.v_right) / 2.0);
  EXPECT_EQ(msg.w(), (hw.measured.v_right - hw.measured.v_left) / 0.4);
  EXPECT_EQ(msg.status(), facetrack::msg::DRIVER_WATCHDOG_STOP);
  EXPECT_EQ(msg.last_command_seq(), 7u);
  // The controller and the camera read the same pose.
  const facetrack::model::RobotPose p = tc::pose_of(msg), c = cf::pose_of(msg);
  EXPECT_EQ(p.phi, hw.pose.phi);
  EXPECT_EQ(c.theta, hw.pose.theta);
}

TEST_P(Convert, PersonSampleBecomesPersonState) {
  cf::PersonSample p;
  p.position = any3();
  p.velocity = any3();
  p.heading = any();
  const auto msg = cf::to_msg(p, 8, 9);
  EXPECT_EQ(msg.x(), p.position.x());
  EXPECT_EQ(msg.z(), p.position.z());
  EXPECT_EQ(msg.v_y(), p.velocity.y());
  EXPECT_EQ(msg.heading(), p.heading);
  EXPECT_EQ(msg.seq(), 9u);
}

INSTANTIATE_TEST_SUITE_P(Seeds, Convert, ::testing::Values(1u, 2u, 3u));

}  // namespace

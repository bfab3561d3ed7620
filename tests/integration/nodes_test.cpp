// Single components on DDS, driven by a test participant: the controller drops bad observations
// and commands zero with a reason; the quantizer turns a non-finite command into zero speeds; the
// driver's watchdog stops the robot when commands stop.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <vector>

#include "dds_support.h"
#include "facetrack/base_tilt_driver/node.h"
#include "facetrack/quantizer_robust_law/node.h"
#include "facetrack/tracking_controller/node.h"
#include "test_support.h"

namespace rt = facetrack::runtime;
namespace msg = facetrack::msg;

namespace {

using facetrack::test::Probe;
using facetrack::test::test_context;
using facetrack::test::test_domain;

msg::FaceObservation observation(std::uint32_t seq, std::int64_t stamp, double xi, double yi, double dx) {
  msg::FaceObservation o;
  o.seq(seq);
  o.stamp_ns(stamp);
  o.detected(true);
  o.x_i(xi);
  o.y_i(yi);
  o.d_x(dx);
  return o;
}

msg::RobotState state_at(std::uint32_t seq, std::int64_t stamp) {
  msg::RobotState s;
  s.seq(seq);
  s.stamp_ns(stamp);
  return s;
}

TEST(TrackingControllerNode, DropsBadObservationsAndCommandsZeroWithAReason) {
  const rt::RunContext ctx = test_context(test_domain(), rt::ClockMode::Lockstep, 4);
  auto node = rt::make_component<facetrack::tracking_controller::TrackingControllerNode>(
      ctx, facetrack::tracking_controller::TrackingControllerConfig{});
  node->start();

  rt::Participant test(ctx.dds, "test", ctx.lockstep());
  Probe<msg::TrackingCommand> commands(test);
  rt::Writer<msg::FaceObservation> obs(test);
  rt::Writer<msg::RobotState> states(test);

  const double nan = std::nan("");
  const std::vector<msg::FaceObservation> sent{observation(0, 0, nan, 0, 40), observation(1, 10, 0, 0, -3),
                                               observation(2, 20, 5, INFINITY, 40), observation(3, 30, 10, -5, 30)};
  for (const auto& o : sent) {
    states.write(state_at(o.seq(), o.stamp_ns()));
    obs.write(o);
  }
  ASSERT_TRUE(commands.wait([](const auto& s) { return s.size() >= 4; }));
  node->join();
  ASSERT_EQ(commands.samples.size(), 4u);
  for (int i = 0; i < 3; ++i) {
    const msg::TrackingCommand& c = commands.samples[static_cast<std::size_t>(i)];
    EXPECT_EQ(c.seq(), static_cast<std::uint32_t>(i));
    EXPECT_EQ(c.mode(), msg::CONTROLLER_INVALID_INPUT) << i;
    EXPECT_EQ(c.v(), 0.0);
    EXPECT_EQ(c.w(), 0.0);
    EXPECT_EQ(c.w_t(), 0.0);
    EXPECT_TRUE(std::isfinite(c.x_e()) && std::isfinite(c.si()));
  }
  // A good observation after bad ones is answered normally.
  EXPECT_EQ(commands.samples[3].mode(), msg::CONTROLLER_TRACKING);
  EXPECT_GT(commands.samples[3].v(), 0.0);
  EXPECT_FALSE(node->failed());
}

TEST(QuantizerNode, NonFiniteCommandBecomesZeroSpeedsWithAReason) {
  const rt::RunContext ctx = test_context(test_domain(), rt::ClockMode::Lockstep, 2);
  auto node = rt::make_component<facetrack::quantizer_robust_law::QuantizerNode>(
      ctx, facetrack::quantizer_robust_law::QuantizerConfig{});
  node->start();
  rt::Participant test(ctx.dds, "test", ctx.lockstep());
  Probe<msg::WheelCommand> wheels(test);
  rt::Writer<msg::TrackingCommand> writer(test);
  msg::TrackingCommand bad;
  bad.seq(0);
  bad.v(0.2);
  bad.b_i()[4] = std::nan("");
  writer.write(bad);
  msg::TrackingCommand good;
  good.seq(1);
  good.v(0.2);
  writer.write(good);
  ASSERT_TRUE(wheels.wait([](const auto& s) { return s.size() >= 2; }));
  node->join();
  EXPECT_EQ(wheels.samples[0].reason(), msg::QUANTIZER_ZERO_INVALID_INPUT);
  EXPECT_EQ(wheels.samples[0].v_left(), 0.0);
  EXPECT_EQ(wheels.samples[0].v_right(), 0.0);
  EXPECT_EQ(wheels.samples[0].w_t(), 0.0);
  EXPECT_EQ(wheels.samples[1].reason(), msg::QUANTIZER_OK);
  EXPECT_NEAR(wheels.samples[1].v_left(), 0.2, 1e-12);
}

// Lockstep never hangs on one lost sample. With nobody answering, the driver re-sends the state
// it waits on; the run folder still holds it once.
TEST(BaseTiltDriverNode, LockstepReSendsTheStateItWaitsOn) {
  rt::RunContext ctx = test_context(test_domain(), rt::ClockMode::Lockstep, 3);
  ctx.lockstep_resend = 0.05;
  ctx.run_dir = facetrack::test::fresh_dir("run");
  rt::Participant test(ctx.dds, "test", ctx.lockstep());
  Probe<msg::RobotState> states(test);
  {
    auto node = rt::make_component<facetrack::base_tilt_driver::BaseTiltDriverNode>(
        ctx, facetrack::base_tilt_driver::DriverConfig{});
    node->start();
    ASSERT_TRUE(states.wait([](const auto& s) { return s.size() >= 3; }));
    node->request_stop();
    node->join();
  }
  for (const auto& s : states.samples) {
    EXPECT_EQ(s.seq(), 0u);
    EXPECT_EQ(s.stamp_ns(), 0);
  }
  EXPECT_EQ(facetrack::test::read_csv(ctx.run_dir + "/robot_state.csv").rows, 1u);
}

// A command seen twice is answered twice with the same wheel command, and recorded once.
TEST(QuantizerNode, AnswersARepeatedCommandAgainAndRecordsItOnce) {
  rt::RunContext ctx = test_context(test_domain(), rt::ClockMode::Lockstep, 2);
  ctx.run_dir = facetrack::test::fresh_dir("run");
  rt::Participant test(ctx.dds, "test", ctx.lockstep());
  Probe<msg::WheelCommand> wheels(test);
  rt::Writer<msg::TrackingCommand> writer(test);
  {
    auto node = rt::make_component<facetrack::quantizer_robust_law::QuantizerNode>(
        ctx, facetrack::quantizer_robust_law::QuantizerConfig{});
    node->start();
    msg::TrackingCommand cmd;
    cmd.seq(0);
    cmd.v(0.1);
    cmd.w(0.2);
    writer.write(cmd);
    ASSERT_TRUE(wheels.wait([](const auto& s) { return s.size() >= 1; }));
    writer.write(cmd);
    ASSERT_TRUE(wheels.wait([](const auto& s) { return s.size() >= 2; }));
    cmd.seq(1);
    writer.write(cmd);
    ASSERT_TRUE(wheels.wait([](const auto& s) { return s.size() >= 3; }));
    node->join();
  }
  EXPECT_EQ(wheels.samples[0].seq(), 0u);
  EXPECT_EQ(wheels.samples[1].seq(), 0u);
  EXPECT_EQ(wheels.samples[1].v_left(), wheels.samples[0].v_left());
  EXPECT_EQ(wheels.samples[2].seq(), 1u);
  EXPECT_EQ(facetrack::test::read_csv(ctx.run_dir + "/wheel_command.csv").rows, 2u);
}

// Real time: one command, then silence. Within command_timeout the driver stops on its own.
TEST(BaseTiltDriverNode, WatchdogStopsTheRobotWhenCommandsStop) {
  const rt::RunContext ctx = test_context(test_domain(), rt::ClockMode::Realtime, 0);
  facetrack::base_tilt_driver::DriverConfig config;  // command_timeout 0.3 s, 50 Hz
  auto node = rt::make_component<facetrack::base_tilt_driver::BaseTiltDriverNode>(ctx, config);
  rt::Participant test(ctx.dds, "test", ctx.lockstep());
  Probe<msg::RobotState> states(test);
  rt::Writer<msg::WheelCommand> writer(test);
  node->start();
  ASSERT_TRUE(writer.wait_for_readers(1, std::chrono::milliseconds(20000)));
  ASSERT_TRUE(states.wait([](const auto& s) { return !s.empty(); }));
  EXPECT_EQ(states.samples.back().status(), msg::DRIVER_IDLE);

  msg::WheelCommand cmd;
  cmd.seq(7);
  cmd.stamp_ns(rt::system_now_ns());
  cmd.v_left(0.1);
  cmd.v_right(0.1);
  cmd.w_t(0.05);
  writer.write(cmd);
  const auto sent = std::chrono::steady_clock::now();
  ASSERT_TRUE(states.wait(
      [](const auto& s) { return !s.empty() && s.back().status() == msg::DRIVER_OK && s.back().v() > 0.0; }));
  ASSERT_TRUE(states.wait([](const auto& s) { return !s.empty() && s.back().status() == msg::DRIVER_WATCHDOG_STOP; }));
  const double stopped_after = std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
  const msg::RobotState last = states.samples.back();
  EXPECT_EQ(last.v(), 0.0);
  EXPECT_EQ(last.w_t(), 0.0);
  EXPECT_EQ(last.last_command_seq(), 7u);
  // Generous upper bound for a loaded CI machine; the lower bound is the contract.
  EXPECT_GE(stopped_after, 0.3);
  EXPECT_LT(stopped_after, 2.0);

  // A stale command (older than command_timeout) is ignored: the robot stays stopped.
  cmd.seq(8);
  cmd.stamp_ns(rt::system_now_ns() - 1000000000LL);
  writer.write(cmd);
  const std::size_t seen = states.samples.size();
  ASSERT_TRUE(states.wait([&](const auto& s) { return s.size() >= seen + 10; }));
  for (std::size_t i = seen; i < states.samples.size(); ++i) {
    EXPECT_EQ(states.samples[i].v(), 0.0);
    EXPECT_EQ(states.samples[i].last_command_seq(), 7u);
  }
  node->request_stop();
  node->join();
}

// Real time: a WheelCommand with a NaN speed from anyone moves nothing; it is counted as dropped
// and ComponentStatus says why.
TEST(BaseTiltDriverNode, RejectsANonFiniteCommandCountsItAndSaysWhy) {
  const rt::RunContext ctx = test_context(test_domain(), rt::ClockMode::Realtime, 0);
  auto node = rt::make_component<facetrack::base_tilt_driver::BaseTiltDriverNode>(
      ctx, facetrack::base_tilt_driver::DriverConfig{});
  rt::Participant test(ctx.dds, "test", ctx.lockstep());
  Probe<msg::RobotState> states(test);
  Probe<msg::ComponentStatus> status(test);
  rt::Writer<msg::WheelCommand> writer(test);
  node->start();
  ASSERT_TRUE(writer.wait_for_readers(1, std::chrono::milliseconds(20000)));
  msg::WheelCommand cmd;
  cmd.seq(3);
  cmd.stamp_ns(rt::system_now_ns());
  cmd.v_left(std::nan(""));
  cmd.v_right(0.2);
  cmd.w_t(0.1);
  writer.write(cmd);
  ASSERT_TRUE(status.wait([](const auto& s) { return !s.empty() && s.back().samples_dropped() >= 1; }));
  const msg::ComponentStatus last = status.samples.back();
  EXPECT_NE(std::string(last.last_error().c_str()).find("WheelCommand seq 3 has a non-finite speed"), std::string::npos)
      << last.last_error().c_str();
  const std::size_t seen = states.samples.size();
  ASSERT_TRUE(states.wait([&](const auto& s) { return s.size() >= seen + 5; }));
  for (std::size_t i = 0; i < states.samples.size(); ++i) {
    EXPECT_EQ(states.samples[i].v(), 0.0);
    EXPECT_EQ(states.samples[i].w_t(), 0.0);
  }
  node->request_stop();
  node->join();
}

}  // namespace

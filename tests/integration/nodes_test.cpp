// Single components on DDS, driven by a test participant: the controller drops bad observations
// and commands zero with a reason; the quantizer turns a non-finite command into zero speeds; the
// driver's watchdog stops the robot when commands stop.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/topic/TopicDataType.hpp>
#include <opencv2/imgcodecs.hpp>

#include "dds_support.h"
#include "facetrack/base_tilt_driver/node.h"
#include "facetrack/quantizer_robust_law/node.h"
#include "facetrack/tracking_controller/node.h"
#include "spawn.h"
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

// Real time, from a stranger: a face 10⁶ px wide, a box outside the image and a stamp 10 s in the
// future are each refused with a zero command and counted; ComponentStatus says why.
TEST(TrackingControllerNode, RefusesImplausibleOrMistimedObservationsInRealTime) {
  const rt::RunContext ctx = test_context(test_domain(), rt::ClockMode::Realtime, 0);
  auto node = rt::make_component<facetrack::tracking_controller::TrackingControllerNode>(
      ctx, facetrack::tracking_controller::TrackingControllerConfig{});
  node->start();
  rt::Participant test(ctx.dds, "test", ctx.lockstep());
  Probe<msg::TrackingCommand> commands(test);
  Probe<msg::ComponentStatus> status(test);
  rt::Writer<msg::FaceObservation> obs(test);
  rt::Writer<msg::RobotState> states(test);
  ASSERT_TRUE(obs.wait_for_readers(1, std::chrono::milliseconds(20000)));
  ASSERT_TRUE(states.wait_for_readers(1, std::chrono::milliseconds(20000)));
  states.write(state_at(0, rt::system_now_ns()));
  const std::int64_t now = rt::system_now_ns();
  const std::vector<msg::FaceObservation> bad{observation(0, now, 0, 0, 1e6), observation(1, now, 500, 0, 40),
                                              observation(2, now + 10'000'000'000, 10, 5, 40)};
  for (const auto& o : bad) {
    const std::size_t before = commands.samples.size();
    obs.write(o);
    ASSERT_TRUE(commands.wait([&](const auto& s) { return s.size() > before; }));
  }
  ASSERT_TRUE(status.wait([](const auto& s) { return !s.empty() && s.back().samples_dropped() >= 3; }));
  for (const auto& c : commands.samples) {
    EXPECT_EQ(c.mode(), msg::CONTROLLER_INVALID_INPUT) << c.seq();
    EXPECT_EQ(c.v(), 0.0);
    EXPECT_EQ(c.w(), 0.0);
    EXPECT_EQ(c.w_t(), 0.0);
  }
  const std::string why = status.samples.back().last_error().c_str();
  EXPECT_NE(why.find("dropped FaceObservation seq 2"), std::string::npos) << why;
  // About -10 s: from the future (-9.9996 prints as -10.000 when the answer came quickly).
  const auto at = why.find("captured -");
  ASSERT_NE(at, std::string::npos) << why;
  const double age = std::stod(why.substr(at + 9));
  EXPECT_LE(age, -9.5) << why;
  EXPECT_GE(age, -10.0) << why;
  node->request_stop();
  node->join();
}

// Real time: when RobotState stops (a stalled driver), the controller no longer knows the pose.
// Past max_state_age every frame is answered with zero, at once (no ramp), so no WheelCommand
// moves the robot; the controller is DEGRADED and says why, and RUNNING again with its error
// cleared once a fresh state comes.
TEST(TrackingControllerNode, StaleRobotStateIsAnsweredWithZeroWheelsAtOnceUntilAFreshOneComes) {
  const rt::RunContext ctx = test_context(test_domain(), rt::ClockMode::Realtime, 0);
  facetrack::tracking_controller::TrackingControllerConfig config;
  auto controller = rt::make_component<facetrack::tracking_controller::TrackingControllerNode>(ctx, config);
  auto quantizer = rt::make_component<facetrack::quantizer_robust_law::QuantizerNode>(
      ctx, facetrack::quantizer_robust_law::QuantizerConfig{});
  controller->start();
  quantizer->start();
  rt::Participant test(ctx.dds, "test", ctx.lockstep());
  Probe<msg::WheelCommand> wheels(test);
  Probe<msg::ComponentStatus> status(test);
  rt::Writer<msg::FaceObservation> obs(test);
  rt::Writer<msg::RobotState> states(test);
  ASSERT_TRUE(obs.wait_for_readers(1, std::chrono::milliseconds(20000)));
  ASSERT_TRUE(states.wait_for_readers(1, std::chrono::milliseconds(20000)));
  // 30 frames a second, a face off centre; the state stops after 1 s and comes back after 2 s.
  std::uint32_t seq = 0;
  std::int64_t stopped_ns = 0, resumed_ns = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (auto next = t0; next < t0 + std::chrono::milliseconds(2600); next += std::chrono::milliseconds(33)) {
    std::this_thread::sleep_until(next);  // a camera's pace, not a wait for an event
    const std::int64_t now = rt::system_now_ns();
    const bool state_stopped = next >= t0 + std::chrono::seconds(1) && next < t0 + std::chrono::seconds(2);
    if (state_stopped && stopped_ns == 0) stopped_ns = now;
    if (!state_stopped && stopped_ns != 0 && resumed_ns == 0) resumed_ns = now;
    if (!state_stopped) states.write(state_at(seq, now));
    obs.write(observation(seq++, now, 40.0, 0.0, 30.0));
  }
  ASSERT_TRUE(wheels.wait([&](const auto& s) { return !s.empty() && s.back().seq() + 1 == seq; }));
  const std::int64_t bound_ns = static_cast<std::int64_t>(config.max_state_age * 1e9);
  // Copies, under the probes' locks: status samples keep coming.
  auto copy = [](auto& probe) {
    std::lock_guard<std::mutex> lock(probe.m);
    return probe.samples;
  };
  const auto got = copy(wheels);
  std::size_t moving_before = 0, after_bound = 0, moving_after_bound = 0;
  for (const auto& w : got) {
    const bool moving = w.v_left() != 0.0 || w.v_right() != 0.0;
    if (w.stamp_ns() < stopped_ns) moving_before += moving ? 1 : 0;
    // A frame captured past the bound (its state is older than max_state_age when it is answered).
    if (w.stamp_ns() > stopped_ns + bound_ns && w.stamp_ns() < resumed_ns) {
      ++after_bound;
      if (moving) {
        ++moving_after_bound;
        ADD_FAILURE() << "WheelCommand seq " << w.seq() << " moves (" << w.v_left() << ", " << w.v_right() << ") "
                      << static_cast<double>(w.stamp_ns() - stopped_ns) * 1e-9 << " s after the last RobotState";
      }
    }
  }
  EXPECT_GT(moving_before, 10u) << "the robot moved while the state was fresh";
  EXPECT_GT(after_bound, 15u);
  EXPECT_EQ(moving_after_bound, 0u);
  EXPECT_TRUE(got.back().v_left() != 0.0 || got.back().v_right() != 0.0) << "moving again once the state is fresh";
  bool degraded = false;
  for (const auto& st : copy(status))
    if (std::string(st.name().c_str()) == "tracking_controller" && st.state() == msg::COMPONENT_DEGRADED &&
        std::string(st.last_error().c_str()).find("no RobotState for more than max_state_age (0.25 s)") !=
            std::string::npos)
      degraded = true;
  EXPECT_TRUE(degraded) << "DEGRADED, saying why";
  ASSERT_TRUE(status.wait([](const auto& s) {
    return !s.empty() && std::string(s.back().name().c_str()) == "tracking_controller" &&
           s.back().state() == msg::COMPONENT_RUNNING;
  }));
  const auto statuses = copy(status);
  for (auto it = statuses.rbegin(); it != statuses.rend(); ++it) {
    if (std::string(it->name().c_str()) != "tracking_controller") continue;
    EXPECT_STREQ(it->last_error().c_str(), "") << "the cleared fault is no longer the last error";
    break;
  }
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

// Real time: commands that stop for longer than dds.command_deadline are reported by the reader
// that misses them and the writer that failed to send, once each, in the log and in
// ComponentStatus (warnings, last_error), while the component runs on.
TEST(QuantizerNode, ReportsAMissedCommandDeadlineInItsStatus) {
  rt::RunContext ctx = test_context(test_domain(), rt::ClockMode::Realtime, 0);
  ctx.dds.command_deadline = 0.2;
  auto node = rt::make_component<facetrack::quantizer_robust_law::QuantizerNode>(
      ctx, facetrack::quantizer_robust_law::QuantizerConfig{});
  node->start();
  rt::Participant test(ctx.dds, "test", ctx.lockstep());
  Probe<msg::WheelCommand> wheels(test);
  Probe<msg::ComponentStatus> status(test);
  rt::Writer<msg::TrackingCommand> writer(test);
  ASSERT_TRUE(writer.wait_for_readers(1, std::chrono::seconds(10)));
  msg::TrackingCommand cmd;
  cmd.seq(0);
  cmd.stamp_ns(rt::system_now_ns());
  cmd.v(0.1);
  writer.write(cmd);
  ASSERT_TRUE(wheels.wait([](const auto& s) { return !s.empty(); }));
  // Then nothing: the deadline passes on both of the quantizer's command topics.
  const std::string missed = "facetrack/testbot/tracking_command: requested deadline missed";
  msg::ComponentStatus reported;
  ASSERT_TRUE(status.wait([&](const auto& s) {
    for (const auto& st : s)
      if (st.last_error().to_string().find(missed) != std::string::npos && st.warnings() > 0) {
        reported = st;
        return true;
      }
    return false;
  })) << (status.samples.empty() ? std::string("no status") : status.samples.back().last_error());
  EXPECT_EQ(reported.state(), msg::COMPONENT_RUNNING);
  EXPECT_NE(reported.last_error().to_string().find("nothing received for 0.2 s"), std::string::npos)
      << reported.last_error();
  EXPECT_FALSE(node->failed());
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

// Real time: whatever a stranger sends the driver, the tilt stays in its range and the speeds
// within the device's limits; a NaN, an infinite or a 1e300 speed stops the robot, a tilt command
// into the stop is refused for the tilt, and each is counted as dropped with its reason in
// ComponentStatus.
struct BadCommand {
  const char* name;
  double v_left, v_right, w_t;
  const char* reason;  // in last_error
  bool at_stop;        // first drive the tilt to its stop
};
void PrintTo(const BadCommand& c, std::ostream* os) { *os << c.name; }
class DriverRefuses : public ::testing::TestWithParam<BadCommand> {};

TEST_P(DriverRefuses, CountsItSaysWhyAndNeverLeavesTheLimits) {
  const BadCommand& bad = GetParam();
  const rt::RunContext ctx = test_context(test_domain(), rt::ClockMode::Realtime, 0);
  facetrack::base_tilt_driver::DriverConfig config;
  config.context.tilt_max = 0.05;  // rad: reached in a fraction of a second
  config.read_period = 1.0 / config.rate;
  auto node = rt::make_component<facetrack::base_tilt_driver::BaseTiltDriverNode>(ctx, config);
  rt::Participant test(ctx.dds, "test", ctx.lockstep());
  Probe<msg::RobotState> states(test);
  Probe<msg::ComponentStatus> status(test);
  rt::Writer<msg::WheelCommand> writer(test);
  node->start();
  ASSERT_TRUE(writer.wait_for_readers(1, std::chrono::milliseconds(20000)));
  std::uint32_t seq = 0;
  auto send = [&](double l, double r, double w_t) {
    msg::WheelCommand cmd;
    cmd.seq(seq++);
    cmd.stamp_ns(rt::system_now_ns());
    cmd.v_left(l);
    cmd.v_right(r);
    cmd.w_t(w_t);
    writer.write(cmd);
  };
  if (bad.at_stop) {
    // Up toward the stop, a command per RobotState, until the tilt is there (braked, it comes
    // within the driver's 1e-4 rad margin rather than exactly onto it).
    for (std::size_t seen = 0, n = 0;; ++n) {
      ASSERT_LT(n, 500u) << "the tilt never reached its stop: phi " << states.samples.back().phi();
      ASSERT_TRUE(states.wait([&](const auto& s) { return s.size() > seen; }));
      seen = states.samples.size();
      if (states.samples.back().phi() >= config.context.tilt_max - 1e-4) break;
      send(0.0, 0.0, 0.8);
    }
  }
  send(bad.v_left, bad.v_right, bad.w_t);
  ASSERT_TRUE(status.wait([](const auto& s) { return !s.empty() && s.back().samples_dropped() >= 1; }));
  const std::string why = status.samples.back().last_error().c_str();
  EXPECT_NE(why.find(bad.reason), std::string::npos) << why;
  const std::size_t seen = states.samples.size();
  ASSERT_TRUE(states.wait([&](const auto& s) { return s.size() >= seen + 5; }));
  for (const auto& st : states.samples) {
    EXPECT_LE(st.phi(), config.context.tilt_max + 1e-12);
    EXPECT_LE(std::abs(st.v_left()), config.max_wheel_speed);
    EXPECT_LE(std::abs(st.v_right()), config.max_wheel_speed);
    EXPECT_LE(std::abs(st.w_t()), config.max_tilt_rate);
  }
  EXPECT_EQ(states.samples.back().w_t(), 0.0);
  if (!bad.at_stop) {
    EXPECT_EQ(states.samples.back().v(), 0.0) << "the robot is stopped";
  }
  node->request_stop();
  node->join();
}

INSTANTIATE_TEST_SUITE_P(
    Kinds, DriverRefuses,
    ::testing::Values(BadCommand{"nan", std::nan(""), 0.2, 0.1, "WheelCommand seq 0 has a non-finite speed", false},
                      BadCommand{"inf", 0.2, INFINITY, 0.1, "WheelCommand seq 0 has a non-finite speed", false},
                      BadCommand{"huge", 1e300, 0.2, 0.1, "WheelCommand seq 0 beyond the limits (v_left 1e+300", false},
                      BadCommand{"huge_tilt", 0.0, 0.0, -1e300, "beyond the limits", false},
                      BadCommand{"tilt_into_the_stop", 0.0, 0.0, 0.5, "drives the tilt (w_t 0.5) into its stop", true}),
    [](const auto& case_info) { return std::string(case_info.param.name); });

}  // namespace

namespace {

// A stranger's type with the driver's type name and any bytes it likes on the wire.
class ForgedWheelCommand : public eprosima::fastdds::dds::TopicDataType {
 public:
  ForgedWheelCommand() {
    setName("facetrack::msg::WheelCommand");
    m_typeSize = 512;
    m_isGetKeyDefined = false;
  }
  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override {
    const auto* bytes = static_cast<std::string*>(data);
    std::memcpy(payload->data, bytes->data(), bytes->size());
    payload->length = static_cast<std::uint32_t>(bytes->size());
    return true;
  }
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t*, void*) override { return false; }
  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override {
    return [data] { return static_cast<std::uint32_t>(static_cast<std::string*>(data)->size()); };
  }
  void* createData() override { return new std::string(); }
  void deleteData(void* data) override { delete static_cast<std::string*>(data); }
  bool getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) override { return false; }
};

}  // namespace

// Bytes that are no WheelCommand, under its type name: a bad encapsulation header (which makes
// fastddsgen's deserialize throw: tests/fuzz/corpus/*/crash-bad_encapsulation_throws) and a
// truncated sample. Fast DDS 2.9 drops both before they are taken here, without a status; should
// one be taken, CheckedType drops it and counts it (RuntimeChecks.CheckedTypeRefuses...). The
// driver neither crashes nor moves nor takes them, and a real command afterwards still drives it.
TEST(DriverRefuses, BytesThatAreNotAWheelCommandAndLivesOn) {
  const rt::RunContext ctx = test_context(test_domain(), rt::ClockMode::Realtime, 0);
  facetrack::base_tilt_driver::DriverConfig config;
  auto node = rt::make_component<facetrack::base_tilt_driver::BaseTiltDriverNode>(ctx, config);
  rt::Participant watch(ctx.dds, "watch", false);
  Probe<msg::RobotState> states(watch);
  Probe<msg::ComponentStatus> status(watch);
  node->start();
  {
    rt::Participant stranger(ctx.dds, "stranger", false);
    eprosima::fastdds::dds::TypeSupport type(new ForgedWheelCommand());
    ASSERT_EQ(type.register_type(stranger.get()), ReturnCode_t::RETCODE_OK);
    auto* topic = stranger.get()->create_topic(rt::topic_name(ctx.dds.robot, "wheel_command"), type.get_type_name(),
                                               eprosima::fastdds::dds::TOPIC_QOS_DEFAULT);
    ASSERT_NE(topic, nullptr);
    struct Matched : eprosima::fastdds::dds::DataWriterListener {
      facetrack::test::Inbox<int> counts;
      void on_publication_matched(eprosima::fastdds::dds::DataWriter*,
                                  const eprosima::fastdds::dds::PublicationMatchedStatus& s) override {
        counts.push(s.current_count);
      }
    } matched;
    auto* writer =
        stranger.publisher()->create_datawriter(topic, stranger.writer_qos(rt::TopicKind::Command), &matched);
    ASSERT_NE(writer, nullptr);
    ASSERT_TRUE(matched.counts.wait([](const auto& c) { return !c.empty() && c.back() == 1; }));
    std::string bad_header("\x55\x01\x00\x00", 4);
    bad_header += std::string(112, '\x42');
    std::string truncated("\x00\x01\x00\x00", 4);
    truncated += std::string(12, '\x01');
    // One at a time (commands are keep-last 1), each acknowledged: it reached the driver's reader.
    for (const std::string* bytes : {&bad_header, &truncated}) {
      ASSERT_TRUE(writer->write(const_cast<std::string*>(bytes)));
      ASSERT_EQ(writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(10, 0)), ReturnCode_t::RETCODE_OK);
    }
    const std::int64_t sent_ns = rt::system_now_ns();
    ASSERT_TRUE(status.wait([&](const auto& s) { return !s.empty() && s.back().stamp_ns() > sent_ns; }));
    {
      std::lock_guard<std::mutex> lock(status.m);  // the listener thread still pushes
      EXPECT_EQ(status.samples.back().samples_in(), 0u) << "a sample that is no WheelCommand was taken";
      EXPECT_EQ(status.samples.back().state(), msg::COMPONENT_RUNNING);
    }
    stranger.publisher()->delete_datawriter(writer);
    stranger.get()->delete_topic(topic);
  }
  {
    std::lock_guard<std::mutex> lock(states.m);
    for (const auto& s : states.samples) EXPECT_EQ(s.v_left(), 0.0);
  }
  // Alive, and it still obeys a real command.
  rt::Participant ours(ctx.dds, "ours", false);
  rt::Writer<msg::WheelCommand> writer(ours);
  ASSERT_TRUE(writer.wait_for_readers(1, std::chrono::seconds(20)));
  for (std::uint32_t seq = 0;
       !states.wait([](const auto& s) { return !s.empty() && s.back().v_left() > 0.0; }, std::chrono::seconds(0));
       ++seq) {
    ASSERT_LT(seq, 2000u) << "the driver never moved on a real command";
    msg::WheelCommand cmd;
    cmd.seq(seq);
    cmd.stamp_ns(rt::system_now_ns());
    cmd.v_left(0.1);
    cmd.v_right(0.1);
    writer.write(cmd);
    states.wait([&](const auto& s) { return s.size() > seq; }, std::chrono::seconds(1));
  }
}

// camera_image: a real-time sim run publishes its overlaid frame as Foxglove's CompressedImage, a
// JPEG of the camera's size at image_rate (10 Hz: the log says so, every image a frame's capture
// time), and what a reader gets decodes; image_rate 0 publishes none.
TEST(CameraImage, IsTheOverlaidFrameAsJpegAtItsRateAndNoneWhenOff) {
  rt::RunContext ctx = test_context(test_domain(), rt::ClockMode::Realtime, 0);
  ctx.dds.robot = "sim_robot";
  rt::Participant test(ctx.dds, "test", false);
  Probe<foxglove::CompressedImage> images(test);
  const std::string run = facetrack::test::fresh_dir("image");
  facetrack::test::Spawned launched({"run", facetrack::test::config_path("sim.yaml"), "--run-dir", run, "--set",
                                     facetrack::test::domain_setting(), "--set", "clock=realtime", "--set",
                                     "duration=5"});
  // However long discovery takes on a loaded host, some images reach this reader (best effort).
  EXPECT_TRUE(images.wait([](const auto& s) { return s.size() >= 5; }));
  ASSERT_EQ(launched.finish(), 0) << launched.output();

  // The log: every image published, at 10 Hz on average (each is a camera frame, 33 ms apart, so
  // one gap may be shorter and the next longer), none before the first frame.
  const auto logged = facetrack::test::read_csv(run + "/camera_image.csv");
  const auto frames = facetrack::test::read_csv(run + "/face_observation.csv");
  ASSERT_GE(logged.rows, 30u) << "10 Hz for 5 s";
  EXPECT_LE(logged.rows, 51u) << "at most 10 Hz";
  const auto& stamps = logged["stamp_ns"];
  const std::set<double> frame_stamps(frames["stamp_ns"].begin(), frames["stamp_ns"].end());
  for (std::size_t i = 0; i < logged.rows; ++i) {
    EXPECT_EQ(frame_stamps.count(stamps[i]), 1u) << "image " << i << " is no frame's capture time";
    EXPECT_GT(logged["bytes"][i], 1000.0);
    EXPECT_EQ(logged.text("format")[i], "jpeg");
    if (i > 0) {
      EXPECT_GT(stamps[i], stamps[i - 1]);
    }
  }
  const double mean_gap = (stamps.back() - stamps.front()) * 1e-9 / static_cast<double>(logged.rows - 1);
  EXPECT_GT(mean_gap, 0.095);
  EXPECT_LT(mean_gap, 0.11);

  // What a reader got: JPEGs of the camera's size, each one logged, the overlay changing.
  std::vector<foxglove::CompressedImage> got;
  {
    std::lock_guard<std::mutex> lock(images.m);
    got = images.samples;
  }
  ASSERT_GE(got.size(), 5u);
  const std::set<double> logged_stamps(stamps.begin(), stamps.end());
  std::set<std::vector<unsigned char>> distinct;
  for (std::size_t i = 0; i < got.size(); ++i) {
    const auto& g = got[i];
    EXPECT_EQ(g.format(), "jpeg");
    EXPECT_EQ(g.frame_id(), "camera");
    const std::vector<unsigned char> bytes(g.data().begin(), g.data().end());
    const cv::Mat img = cv::imdecode(bytes, cv::IMREAD_COLOR);
    ASSERT_FALSE(img.empty()) << "image " << i << " is no JPEG";
    EXPECT_EQ(img.cols, 320);
    EXPECT_EQ(img.rows, 240);
    distinct.insert(bytes);
    const auto stamp = static_cast<double>(rt::Topic<foxglove::CompressedImage>::stamp_ns(g));
    EXPECT_EQ(logged_stamps.count(stamp), 1u) << "image " << i << " is logged";
  }
  EXPECT_GT(distinct.size(), got.size() / 2) << "the overlay changes from image to image";

  const std::string off =
      facetrack::test::run_config("run", facetrack::test::config_path("sim.yaml"), "no_image",
                                  {"clock=realtime", "duration=1", "components.camera_face_detector.image_rate=0"});
  EXPECT_FALSE(std::filesystem::exists(off + "/camera_image.csv"));
}

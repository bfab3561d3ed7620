// One robot, one writer: a second deployment with the same robot name on the same domain is
// refused before it announces anything, leaving the first one's run bit-identical to a run alone;
// and a second writer of WheelCommand makes the driver stop the robot and report DEGRADED,
// naming both writers, until it goes.
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <thread>

#include "dds_support.h"
#include "facetrack/app/deployment.h"
#include "facetrack/app/runner.h"
#include "spawn.h"
#include "test_support.h"

namespace ft = facetrack::test;
namespace fa = facetrack::app;
namespace rt = facetrack::runtime;
namespace msg = facetrack::msg;
using Clock = std::chrono::steady_clock;

namespace {

std::string domain_of(int slot) { return "domain=" + std::to_string(ft::test_domain(slot)); }

TEST(OneRobotOneWriter, ASecondDeploymentWithTheSameRobotIsRefusedAndTheFirstRunIsUnchanged) {
  const std::string first = ft::fresh_dir("first"), alone = ft::fresh_dir("alone"), second = ft::fresh_dir("second");
  // Long enough in lockstep that the second deployment starts while the first runs.
  const std::vector<std::string> common{"--set", "duration=240", "--set",
                                        "components.camera_face_detector.pixel_noise=0.5"};
  std::vector<std::string> args{"run", ft::config_path("sim.yaml"), "--run-dir", first, "--set", domain_of(0)};
  args.insert(args.end(), common.begin(), common.end());
  ft::Spawned running(args);
  ASSERT_TRUE(running.read_until("mode=TRACKING")) << running.output();
  const ft::ProcessResult refused = ft::run_facetrack(
      {"run", ft::config_path("sim.yaml"), "--run-dir", second, "--set", domain_of(0), "--set", "duration=240"});
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  const std::string expected =
      "facetrack: robot 'sim_robot' is in use on domain " + std::to_string(ft::test_domain(0)) + ": ";
  const auto at = refused.output.find(expected);
  ASSERT_NE(at, std::string::npos) << refused.output;
  const std::string line = refused.output.substr(at, refused.output.find('\n', at) - at);
  EXPECT_NE(line.find("its base_tilt_driver runs on "), std::string::npos) << line;  // this host's claim
  EXPECT_NE(line.find(", pid " + std::to_string(running.pid()) + ";"), std::string::npos) << line;
  EXPECT_EQ(running.finish(), 0) << running.output();
  std::vector<std::string> solo{"run", ft::config_path("sim.yaml"), "--run-dir", alone, "--set", domain_of(1)};
  solo.insert(solo.end(), common.begin(), common.end());
  ASSERT_EQ(ft::run_facetrack(solo).exit_code, 0);
  for (const char* f : {"tracking_command.csv", "wheel_command.csv", "robot_state.csv"})
    EXPECT_EQ(ft::read_file(first + "/" + f), ft::read_file(alone + "/" + f)) << f << " differs from a run alone";
}

// Across hosts there is no shared lock: discovery tells. A process of this deployment is found by
// its participant's announcement (name, host, pid), within the wait, before anything starts.
TEST(OneRobotOneWriter, DiscoveryFindsTheRobotInUseByAnotherProcess) {
  const int domain = ft::test_domain();
  const std::string dir = ft::fresh_dir("discovered");
  ft::Spawned driver({"run", ft::config_path("sim.yaml"), "--only", "base_tilt_driver", "--run-dir", dir, "--set",
                      "domain=" + std::to_string(domain), "--set", "clock=realtime", "--set", "duration=60"});
  fa::Deployment d = fa::load_deployment(ft::config_path("sim.yaml"), {"domain=" + std::to_string(domain)});
  d.discovery_wait = 10.0;  // an upper bound: the check returns as soon as discovery shows it
  const rt::RunContext ctx = d.context("");
  const auto start = Clock::now();
  const std::string error = ft::error_of([&] { fa::check_robot_free(d, ctx, {"base_tilt_driver"}); });
  EXPECT_EQ(error, "robot 'sim_robot' is in use on domain " + std::to_string(domain) +
                       ": facetrack.sim_robot.base_tilt_driver on " + rt::host_name() + ", pid " +
                       std::to_string(driver.pid()) +
                       " is running; stop it, or give this deployment another robot name");
  RecordProperty("found_after_s", std::to_string(std::chrono::duration<double>(Clock::now() - start).count()));
  d.discovery_wait = 1.0;
  EXPECT_EQ(ft::error_of([&] { fa::check_robot_free(d, ctx, {"camera_face_detector"}); }).find("in use"),
            std::string::npos)
      << "another component of the same robot is no clash";
  kill(driver.pid(), SIGTERM);
  EXPECT_EQ(driver.finish(), 0) << driver.output();
}

// A composed real-time run of sim.yaml on its own domain, tracking, and a stranger's participant
// on that domain that reads the components' status.
struct WatchedRun {
  explicit WatchedRun(const std::string& name)
      : domain(ft::test_domain()),
        running({"run", ft::config_path("sim.yaml"), "--run-dir", ft::fresh_dir(name), "--set",
                 "domain=" + std::to_string(domain), "--set", "clock=realtime", "--set", "duration=60"}),
        test(context(domain), "stranger", false),
        status(test) {}
  static rt::DdsSettings context(int domain) {
    rt::RunContext ctx = ft::test_context(domain, rt::ClockMode::Realtime, 0);
    ctx.dds.robot = "sim_robot";
    return ctx.dds;
  }
  // A predicate on the status samples: the driver's latest is `want`.
  static auto driver_is(msg::ComponentState want) {
    return [want](const std::vector<msg::ComponentStatus>& all) {
      for (auto it = all.rbegin(); it != all.rend(); ++it)
        if (std::string(it->name().c_str()) == "base_tilt_driver") return it->state() == want;
      return false;
    };
  }
  int domain;
  ft::Spawned running;
  rt::Participant test;
  ft::Probe<msg::ComponentStatus> status;
};

TEST(OneRobotOneWriter, ASecondWheelCommandWriterStopsTheDriverUntilItGoes) {
  WatchedRun w("second_writer");
  ASSERT_TRUE(w.running.read_until("mode=TRACKING")) << w.running.output();
  auto& status = w.status;
  auto& test = w.test;
  ft::Probe<msg::RobotState> states(test);
  auto is_driver = [](const msg::ComponentStatus& s) { return std::string(s.name().c_str()) == "base_tilt_driver"; };
  const auto driver_state = WatchedRun::driver_is;
  ASSERT_TRUE(status.wait(driver_state(msg::COMPONENT_RUNNING)));
  auto writer = std::make_unique<rt::Writer<msg::WheelCommand>>(test);
  const auto joined = Clock::now();
  ASSERT_TRUE(status.wait(driver_state(msg::COMPONENT_DEGRADED), std::chrono::seconds(5)));
  const double degraded_s = std::chrono::duration<double>(Clock::now() - joined).count();
  EXPECT_LT(degraded_s, 1.0);
  RecordProperty("degraded_after_s", std::to_string(degraded_s));
  {
    std::lock_guard<std::mutex> lock(status.m);
    for (auto it = status.samples.rbegin(); it != status.samples.rend(); ++it) {
      if (!is_driver(*it)) continue;
      const std::string why = it->last_error().c_str();
      EXPECT_NE(why.find("2 writers on facetrack/sim_robot/wheel_command"), std::string::npos) << why;
      EXPECT_NE(why.find("facetrack.sim_robot.quantizer_robust_law"), std::string::npos) << why;
      EXPECT_NE(why.find("facetrack.sim_robot.stranger"), std::string::npos) << why;
      break;
    }
  }
  // Stopped: the RobotState after the refusal reports zero wheel speeds.
  const std::size_t seen = states.samples.size();
  ASSERT_TRUE(states.wait(
      [&](const auto& s) { return s.size() > seen + 5 && s.back().v_left() == 0.0 && s.back().v_right() == 0.0; }));
  writer.reset();
  ASSERT_TRUE(status.wait(driver_state(msg::COMPONENT_RUNNING), std::chrono::seconds(5))) << "one writer again";
  kill(w.running.pid(), SIGTERM);
  EXPECT_EQ(w.running.finish(), 0) << w.running.output();
}

// Plain mode: a stranger's WheelCommand writer whose participant stays on the domain (its lease
// far off) stops the robot within 50 ms of matching, and releases it within command_timeout +
// 0.2 s of its last sample: a writer that sends nothing commands nothing.
TEST(OneRobotOneWriter, AStrangerThatStopsWritingReleasesTheRobotWithinTheCommandTimeout) {
  WatchedRun w("quiet_stranger");
  ASSERT_TRUE(w.running.read_until("mode=TRACKING")) << w.running.output();
  auto& status = w.status;
  const auto driver_state = WatchedRun::driver_is;
  ASSERT_TRUE(status.wait(driver_state(msg::COMPONENT_RUNNING)));
  rt::Writer<msg::WheelCommand> writer(w.test);
  ASSERT_TRUE(writer.wait_for_readers(1, std::chrono::milliseconds(20000)));
  const auto matched = Clock::now();
  ASSERT_TRUE(status.wait(driver_state(msg::COMPONENT_DEGRADED), std::chrono::seconds(5)));
  const double stopped_s = std::chrono::duration<double>(Clock::now() - matched).count();
  EXPECT_LT(stopped_s, 0.05 * ft::kTimingSlack);
  RecordProperty("stopped_after_s", std::to_string(stopped_s));
  // A second of zero commands at 30 Hz, then silence; the participant and its writer stay.
  const auto t0 = Clock::now();
  std::uint32_t seq = 0;
  for (auto next = t0; next < t0 + std::chrono::seconds(1); next += std::chrono::milliseconds(33)) {
    std::this_thread::sleep_until(next);  // a writer's pace
    msg::WheelCommand c;
    c.seq(seq++);
    c.stamp_ns(rt::system_now_ns());
    writer.write(c);
  }
  const auto last = Clock::now();
  ASSERT_TRUE(status.wait(driver_state(msg::COMPONENT_RUNNING), std::chrono::seconds(5)))
      << "a quiet stranger still holds the robot";
  const double released_s = std::chrono::duration<double>(Clock::now() - last).count();
  const double command_timeout = 0.3;  // sim.yaml's
  EXPECT_LT(released_s, command_timeout + 0.2 * ft::kTimingSlack);
  EXPECT_GT(released_s, command_timeout - 0.1) << "released by the stranger's silence, not at once";
  RecordProperty("released_after_last_sample_s", std::to_string(released_s));
  kill(w.running.pid(), SIGTERM);
  EXPECT_EQ(w.running.finish(), 0) << w.running.output();
}

}  // namespace

// The end of a lockstep run waits for discovery to settle, so a recorder whose readers are still
// being announced gets the run: a peer that has shown its endpoints lets it settle, and a peer that
// shows none (a topic tool, which only looks) holds it to the deadline.
TEST(DiscoverySettles, OnceEveryPeerHasShownAnEndpoint) {
  const int domain = ft::test_domain();
  const rt::RunContext ctx = ft::test_context(domain, rt::ClockMode::Realtime, 0);
  rt::Participant here(ctx.dds, "settle_probe", false);
  const auto settled_within = [&](int ms) {
    return here.discovery().wait_for_peer_endpoints(Clock::now() + std::chrono::milliseconds(ms),
                                                    std::chrono::milliseconds(50));
  };
  const auto discovered = [&](int pid) {
    const auto seen = [&] {
      for (const auto& p : here.discovery().peers())
        if (p.pid == pid) return true;
      return false;
    };
    const auto until = Clock::now() + std::chrono::seconds(20);
    while (!seen() && here.discovery().wait_for_change(until)) {
    }
    return seen();
  };
  EXPECT_TRUE(settled_within(2000)) << "alone on the domain";

  const std::string dir = ft::fresh_dir("settle");
  ft::Spawned driver({"run", ft::config_path("sim.yaml"), "--only", "base_tilt_driver", "--run-dir", dir, "--set",
                      "domain=" + std::to_string(domain), "--set", "clock=realtime", "--set", "duration=60"});
  ASSERT_TRUE(discovered(driver.pid()));
  EXPECT_TRUE(settled_within(10000)) << "the driver's endpoints come soon after its participant";
  EXPECT_FALSE(here.discovery().endpoints().empty());
  kill(driver.pid(), SIGTERM);
  EXPECT_EQ(driver.finish(), 0) << driver.output();

  // It looks for 8 s, finds nothing, and says so.
  ft::Spawned tool({"topics", "--domain", std::to_string(domain), "--timeout", "8"});
  ASSERT_TRUE(discovered(tool.pid()));
  EXPECT_FALSE(settled_within(1000)) << "a peer with no endpoint";
  EXPECT_NE(tool.finish(), 0) << tool.output();
}

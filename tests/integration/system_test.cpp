// The whole system in simulation, through the facetrack binary: the static person is reached in
// composed and in launch mode, the errors decay at the rates of (20), composed and launched runs
// are identical, two robots share a domain without cross-talk, and launch supervises its children.
#include <gtest/gtest.h>

#include <poll.h>
#include <signal.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <future>

#include "spawn.h"
#include "test_support.h"

namespace ft = facetrack::test;

namespace {

const char* kTrajectoryFiles[] = {"face_observation", "tracking_command", "wheel_command", "robot_state",
                                  "person_state"};

// Runs config/sim.yaml (static person, no quantization) with `extra` overrides.
std::string run_sim(const std::string& command, const std::string& name, const std::vector<std::string>& extra = {}) {
  return ft::run_config(command, ft::config_path("sim.yaml"), name, extra);
}

void expect_static_person_reached(const std::string& dir) {
  const ft::Csv cmd = ft::read_csv(dir + "/tracking_command.csv");
  ASSERT_EQ(cmd.rows, 900u);  // 30 s at 30 Hz
  // The start is far from the goal, as the acceptance asks.
  EXPECT_GE(std::abs(cmd["x_e"].front()), 30.0);
  EXPECT_GE(std::abs(cmd["y_e"].front()), 15.0);
  EXPECT_GE(std::abs(cmd["d_e"].front()), 10.0);
  EXPECT_LT(std::abs(cmd["x_e"].back()), 1.0);
  EXPECT_LT(std::abs(cmd["y_e"].back()), 1.0);
  EXPECT_LT(std::abs(cmd["d_e"].back()), 1.0);
  EXPECT_NEAR(cmd["stamp_ns"].back(), 899 * 33333333.0, 1.0);
  for (double m : cmd["mode"]) ASSERT_EQ(m, 1.0) << "every step is TRACKING";
  const std::string summary = ft::read_file(dir + "/summary.json");
  EXPECT_NE(summary.find("\"frames\": 900"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"final_mode\": \"TRACKING\""), std::string::npos) << summary;
}

TEST(StaticPerson, ReachedWithin30SecondsComposed) { expect_static_person_reached(run_sim("run", "composed")); }

TEST(StaticPerson, ReachedWithin30SecondsLaunched) { expect_static_person_reached(run_sim("launch", "launched")); }

TEST(Lockstep, ComposedAndLaunchedRunsLogTheSameTrajectory) {
  const std::string a = run_sim("run", "composed", {"components.camera_face_detector.pixel_noise=0.5"});
  const std::string b = run_sim("launch", "launched", {"components.camera_face_detector.pixel_noise=0.5"});
  for (const char* f : kTrajectoryFiles) {
    const std::string path_a = a + "/" + f + ".csv", path_b = b + "/" + f + ".csv";
    const std::string text_a = ft::read_file(path_a);
    EXPECT_GT(text_a.size(), 1000u) << f;
    EXPECT_EQ(text_a, ft::read_file(path_b)) << f << " differs between composed and launched";
  }
}

// launch.groups: two components per process, the same trajectory as composed.
TEST(Lockstep, GroupedProcessesLogTheSameTrajectoryAsComposed) {
  const std::string a = run_sim("run", "composed", {"components.camera_face_detector.pixel_noise=0.5"});
  const std::string dir = ft::fresh_dir("grouped");
  const ft::ProcessResult r = ft::run_facetrack(
      {"launch", ft::config_path("sim.yaml"), "--run-dir", dir, "--set", ft::domain_setting(), "--set",
       "components.camera_face_detector.pixel_noise=0.5", "--set",
       "launch.groups=camera_face_detector,tracking_controller quantizer_robust_law,base_tilt_driver"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("\ncamera_face_detector+tracking_controller | "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\nquantizer_robust_law+base_tilt_driver | "), std::string::npos) << r.output;
  for (const char* f : kTrajectoryFiles)
    EXPECT_EQ(ft::read_file(a + "/" + f + ".csv"), ft::read_file(dir + "/" + f + ".csv")) << f;
}

struct Channel {
  const char* column;
  double rate;      // ρβ of (20), 1/s
  double from, to;  // s: the fit window, while the error is well above numerical noise
};
// Names the case in gtest's messages (ctest names carry no values: NO_PRETTY_VALUES).
void PrintTo(const Channel& c, std::ostream* os) { *os << c.column; }

class DecayRate : public ::testing::TestWithParam<Channel> {};

// log|e(t)| is fitted by least squares; its slope must be within 10% of -ρβ.
TEST_P(DecayRate, MatchesEquation20WithinTenPercent) {
  const Channel ch = GetParam();
  const std::string dir = run_sim("run", ch.column, {"components.quantizer_robust_law.mode=none"});
  const ft::Csv cmd = ft::read_csv(dir + "/tracking_command.csv");
  const double slope = ft::log_slope(cmd, ch.column, ch.from, ch.to);
  EXPECT_NEAR(-slope, ch.rate, 0.1 * ch.rate) << ch.column << " decays at " << -slope << " 1/s";
}

INSTANTIATE_TEST_SUITE_P(Errors, DecayRate,
                         ::testing::Values(Channel{"x_e", 0.4, 0.0, 15.0}, Channel{"y_e", 1.5, 0.0, 5.0},
                                           Channel{"d_e", 0.2, 0.0, 25.0}),
                         [](const auto& case_info) { return std::string(case_info.param.column); });

TEST(TwoRobots, OnOneDomainNeitherSeesTheOther) {
  // alpha alone, then alpha and beta at once on one domain: alpha's run must not change at all.
  const std::string alone = run_sim("run", "alpha_alone", {"robot=alpha"});
  auto alpha = std::async(std::launch::async, [] { return run_sim("run", "alpha_shared", {"robot=alpha"}); });
  auto beta = std::async(std::launch::async, [] {
    return run_sim("launch", "beta_shared",
                   {"robot=beta", "components.camera_face_detector.person.start=[-0.3, 1.5, 2.0]"});
  });
  const std::string shared = alpha.get();
  const std::string beta_dir = beta.get();
  for (const char* f : kTrajectoryFiles)
    EXPECT_EQ(ft::read_file(alone + "/" + f + ".csv"), ft::read_file(shared + "/" + f + ".csv"))
        << f << ": alpha's run changed when beta shared its domain";
  const ft::Csv b = ft::read_csv(beta_dir + "/tracking_command.csv");
  ASSERT_EQ(b.rows, 900u);
  EXPECT_GT(std::abs(b["x_e"].front() - ft::read_csv(shared + "/tracking_command.csv")["x_e"].front()), 10.0)
      << "the two robots must see different people";
  EXPECT_LT(std::abs(b["x_e"].back()), 1.0);
}

// launch: a child that dies once its restart budget is spent (none here) takes the run down with
// a non-zero exit, and the others are stopped.
TEST(Launch, ExitsNonZeroWhenAComponentDiesPastItsRestarts) {
  const std::string dir = ft::fresh_dir("killed");
  ft::Spawned launcher({"launch", ft::config_path("sim.yaml"), "--run-dir", dir, "--set", ft::domain_setting(), "--set",
                        "clock=realtime", "--set", "duration=120", "--set", "launch.max_restarts=0"});
  ASSERT_TRUE(launcher.read_until("tracking_controller | ")) << launcher.output();
  ASSERT_TRUE(launcher.read_until("mode=TRACKING")) << launcher.output();
  const auto victim = ft::find_processes({"--only", "quantizer_robust_law", dir});
  ASSERT_EQ(victim.size(), 1u);
  kill(victim[0], SIGKILL);
  EXPECT_EQ(launcher.finish(), 1) << launcher.output();
  EXPECT_NE(launcher.output().find("launch: quantizer_robust_law killed by SIGKILL (9), more than 0 crashes in 60 s; "
                                   "stopping the others"),
            std::string::npos)
      << launcher.output();
  EXPECT_TRUE(ft::find_processes({"--only", dir}).empty()) << "children left running";
  // The driver left the robot stopped on its way out.
  EXPECT_NE(launcher.output().find("base_tilt_driver | "), std::string::npos);
  EXPECT_NE(launcher.output().find("stopped: zero speeds written to sim"), std::string::npos);
}

// launch itself killed with SIGKILL: its children are told to stop (SIGTERM, PR_SET_PDEATHSIG),
// stop cleanly, and the last of them writes summary.json; the driver leaves the robot stopped.
TEST(Launch, KilledWithSigkillStillLeavesAStoppedRobotAndASummary) {
  const std::string dir = ft::fresh_dir("launch_killed");
  ft::Spawned launcher({"launch", ft::config_path("sim.yaml"), "--run-dir", dir, "--set", ft::domain_setting(), "--set",
                        "clock=realtime", "--set", "duration=120"});
  ASSERT_TRUE(launcher.read_until("mode=TRACKING")) << launcher.output();
  const auto children = ft::find_processes({"--only ", dir});
  ASSERT_EQ(children.size(), 4u);
  std::vector<int> exits;  // pidfds: an event when each child (not ours to wait for) ends
  for (pid_t pid : children) exits.push_back(static_cast<int>(syscall(SYS_pidfd_open, pid, 0)));
  kill(launcher.pid(), SIGKILL);
  for (int fd : exits) {
    ASSERT_GE(fd, 0);
    pollfd p{fd, POLLIN, 0};
    EXPECT_EQ(poll(&p, 1, 10000), 1) << "a child outlived its launcher by 10 s";
    close(fd);
  }
  const std::string summary = ft::read_file(dir + "/summary.json");
  EXPECT_NE(summary.find("\"run_mode\": \"distributed\""), std::string::npos) << summary;
  EXPECT_EQ(summary.substr(summary.size() - 2), "}\n");
  const std::string status = ft::read_file(dir + "/component_status_base_tilt_driver.csv");
  EXPECT_NE(status.find(",base_tilt_driver,2,"), std::string::npos) << "the driver ended DONE, after its zero";
}

// SIGINT, SIGTERM and SIGHUP (a closed terminal) stop every component cleanly: the driver writes
// its zero, and the run has its summary.
struct StopSignal {
  int number;
  const char* name;
};
void PrintTo(const StopSignal& s, std::ostream* os) { *os << s.name; }

class LaunchStops : public ::testing::TestWithParam<StopSignal> {};

TEST_P(LaunchStops, EveryComponentOnTheSignal) {
  const std::string dir = ft::fresh_dir("signal");
  ft::Spawned launcher({"launch", ft::config_path("sim.yaml"), "--run-dir", dir, "--set", ft::domain_setting(), "--set",
                        "clock=realtime", "--set", "duration=120"});
  ASSERT_TRUE(launcher.read_until("mode=TRACKING")) << launcher.output();
  kill(launcher.pid(), GetParam().number);
  EXPECT_EQ(launcher.finish(), 0) << launcher.output();
  EXPECT_NE(
      launcher.output().find("launch: signal " + std::to_string(GetParam().number) + ", stopping every component"),
      std::string::npos);
  EXPECT_TRUE(ft::find_processes({"--only", dir}).empty()) << "children left running";
  EXPECT_NE(launcher.output().find("stopped: zero speeds written to sim"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir + "/summary.json"));
}

INSTANTIATE_TEST_SUITE_P(Signals, LaunchStops,
                         ::testing::Values(StopSignal{SIGINT, "SIGINT"}, StopSignal{SIGTERM, "SIGTERM"},
                                           StopSignal{SIGHUP, "SIGHUP"}),
                         [](const auto& case_info) { return std::string(case_info.param.name); });

// A closed stdout never stops a run: `facetrack run ... | head -n 2` completes every frame, and
// its files are whole.
TEST(ClosedStdout, NeitherKillsNorStopsTheRun) {
  for (const std::string command : {"run", "launch"}) {
    const std::string dir = ft::fresh_dir("pipe_" + command);
    const std::string script =
        ft::write_file(dir, "pipe.sh",
                       "'" + std::string(FACETRACK_BIN) + "' " + command + " '" + ft::config_path("sim.yaml") +
                           "' --run-dir '" + dir + "/run' --set " + ft::domain_setting() +
                           " --set duration=5 | head -n 2 >/dev/null\n" + "echo \"exit ${PIPESTATUS[0]}\"\n");
    FILE* p = popen(("bash '" + script + "'").c_str(), "r");
    ASSERT_NE(p, nullptr);
    std::string out;
    char buf[256];
    while (std::fgets(buf, sizeof buf, p) != nullptr) out += buf;
    pclose(p);
    EXPECT_EQ(out, "exit 0\n") << command;
    const ft::Csv state = ft::read_csv(dir + "/run/robot_state.csv");
    EXPECT_EQ(state.rows, 151u) << command << ": every frame, and the state after the last";
    EXPECT_TRUE(std::filesystem::exists(dir + "/run/summary.json")) << command;
    const std::string csv = ft::read_file(dir + "/run/tracking_command.csv");
    EXPECT_EQ(csv.back(), '\n') << command << ": no row cut short";
  }
}

}  // namespace

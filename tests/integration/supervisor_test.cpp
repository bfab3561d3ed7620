// facetrack launch supervising a real-time deployment on the emulated Create 2 and Dynamixel:
// every component killed with SIGKILL in turn is restarted and the loop converges again, the
// robot is stopped meanwhile (measured from the bytes the emulators receive), and a closed stdout
// or a SIGHUP ends with a zero Drive Direct and a whole summary.json.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "dds_support.h"
#include "emulated_devices.h"
#include "facetrack/app/supervisor.h"
#include "facetrack/runtime/component.h"
#include "spawn.h"
#include "test_support.h"

namespace ft = facetrack::test;
namespace em = facetrack::emulators;
namespace msg = facetrack::msg;
using Clock = std::chrono::steady_clock;

namespace {

using Devices = ft::EmulatedDevices;

std::vector<std::string> launch_args(const std::string& run, const Devices& devices, double duration) {
  std::vector<std::string> args{"launch",    ft::config_path("scenarios/emulated.yaml"),
                                "--run-dir", run,
                                "--set",     ft::domain_setting(),
                                "--set",     "duration=" + std::to_string(duration),
                                "--set",     "launch.status_period=1"};
  for (const auto& s : devices.overrides()) args.push_back(s);
  return args;
}

pid_t pid_of(const std::string& component, const std::string& run) {
  const auto pids = ft::find_processes({"--only " + component + " ", run});
  return pids.size() == 1 ? pids[0] : -1;
}

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Seconds from `from_ns` until the loop is back within 2 px on every error for good: the frame
// after the last one outside that band before `to_ns`, followed by at least 15 frames (half a
// second) inside it. 0 when nothing left the band; -1 when it never came back.
double reconverged_after(const ft::Csv& cmd, double from_ns, double to_ns) {
  double last_bad = -1.0, back = -1.0;
  std::size_t good_after = 0;
  for (std::size_t i = 0; i < cmd.rows; ++i) {
    const double t = cmd["stamp_ns"][i];
    if (t < from_ns || t >= to_ns) continue;
    const bool in = cmd["mode"][i] == 1.0 && std::abs(cmd["x_e"][i]) < 2.0 && std::abs(cmd["y_e"][i]) < 2.0 &&
                    std::abs(cmd["d_e"][i]) < 2.0;
    if (!in) {
      last_bad = t;
      back = -1.0;
      good_after = 0;
    } else if (good_after++ == 0) {
      back = t;
    }
  }
  if (good_after < 15) return -1.0;
  return last_bad < 0.0 ? 0.0 : (back - from_ns) * 1e-9;
}

const std::vector<std::string> kVictims{"tracking_controller", "quantizer_robust_law", "camera_face_detector",
                                        "base_tilt_driver"};

TEST(Supervisor, RestartsEachKilledComponentWhileTheOthersRunOn) {
  const std::string run = ft::fresh_dir("supervised");
  Devices devices(ft::fresh_dir("dev"));
  // The driver goes last and gets longest: its successor's odometry starts over, so the face is
  // off centre by ~35 px and the distance error decays at the gain's own pace.
  constexpr double kSettle = 8.0, kEvery = 6.0, kLast = 15.0;
  const double duration = kSettle + kEvery * static_cast<double>(kVictims.size() - 1) + kLast;
  const auto launched = Clock::now();
  ft::Spawned launcher(launch_args(run, devices, duration));
  ASSERT_TRUE(launcher.read_until("mode=TRACKING")) << launcher.output();
  const auto started = Clock::now();
  std::map<std::string, double> kill_ns;  // system clock
  for (std::size_t k = 0; k < kVictims.size(); ++k) {
    const std::string& victim = kVictims[k];
    // Each kill comes once the loop has had time to converge again.
    while (since(started) < kSettle + kEvery * static_cast<double>(k))
      ASSERT_TRUE(launcher.read_until("\n")) << launcher.output();
    std::map<std::string, pid_t> before;
    for (const auto& c : kVictims) before[c] = pid_of(c, run);
    ASSERT_GT(before[victim], 0) << victim << launcher.output();
    const auto locks = facetrack::app::shm_locks_of(before[victim]);
    EXPECT_FALSE(locks.empty()) << victim << " holds no Fast DDS shared-memory lock";
    const auto killed = Clock::now();
    kill_ns[victim] = static_cast<double>(facetrack::runtime::system_now_ns());
    kill(before[victim], SIGKILL);
    ASSERT_TRUE(launcher.read_until("launch: " + victim + " restarted (pid ")) << launcher.output();
    RecordProperty(victim + "_respawned_s", std::to_string(since(killed)));

    for (const auto& [c, pid] : before) {
      if (c == victim) continue;
      EXPECT_EQ(pid_of(c, run), pid) << c << " kept running while " << victim << " restarted";
    }
    EXPECT_NE(pid_of(victim, run), before[victim]);
    // What the dead process left in /dev/shm is gone; only locks others still hold remain.
    for (const auto& lock : locks) {
      const std::string path = "/dev/shm/" + lock;
      if (!std::filesystem::exists(path)) continue;
      EXPECT_EQ(facetrack::app::remove_dead_shm({lock}), 0u) << path << " was left behind by " << victim;
    }
    if (victim == "base_tilt_driver") {
      // The supervisor's last act for the dead driver, before its successor starts, is a zero
      // Drive Direct; the successor's first is another. Before it, only what the dead driver
      // wrote just before dying can arrive (bytes in flight, read by the emulator a moment later).
      const auto zero = devices.first_drive_after(killed, true);
      ASSERT_TRUE(zero.has_value()) << "no zero Drive Direct after the driver died";
      const double zero_s = std::chrono::duration<double>(zero->at - killed).count();
      EXPECT_LE(zero_s, 0.3 + 0.05) << "the base kept its last Drive Direct for " << zero_s << " s";
      RecordProperty("driver_killed_zero_drive_after_s", std::to_string(zero_s));
      for (const auto& d : devices.base.drives()) {
        if (d.at < killed || d.at >= zero->at) continue;
        EXPECT_LT(std::chrono::duration<double>(d.at - killed).count(), 0.05) << "a Drive Direct after the kill";
      }
    } else {
      // Upstream is down: the driver's watchdog stops the base within command_timeout + 50 ms.
      const auto zero = devices.first_drive_after(killed, true);
      ASSERT_TRUE(zero.has_value()) << "no zero Drive Direct after " << victim << " died";
      const double zero_s = std::chrono::duration<double>(zero->at - killed).count();
      EXPECT_LE(zero_s, 0.3 + 0.05) << victim;
      RecordProperty(victim + "_zero_drive_after_s", std::to_string(zero_s));
    }
  }
  EXPECT_EQ(launcher.finish(), 0) << launcher.output();
  // One deadline for all, restarted processes too: none runs its own `duration` from its restart.
  const double total = since(launched);
  EXPECT_LT(total, duration + 4.0) << "start-up, the deadline, and the stop";
  RecordProperty("wall_s_for_duration_s", std::to_string(total) + " for " + std::to_string(duration));
  EXPECT_NE(launcher.output().find("launch: status: tracking_controller up (pid "), std::string::npos);
  EXPECT_NE(launcher.output().find("restarts 1, last error: killed by SIGKILL (9)"), std::string::npos)
      << launcher.output();
  // The loop converges again after each restart (the restarted driver's odometry starts over, so
  // the face is off centre until it does).
  // Restarted: the successor reports RUNNING (its first status row after the kill, appended to
  // the run folder) within 2 s of the kill.
  for (const auto& victim : kVictims) {
    const ft::Csv st = ft::read_csv(run + "/component_status_" + victim + ".csv");
    double running = -1.0;
    for (std::size_t i = 0; i < st.rows && running < 0.0; ++i)
      if (st["stamp_ns"][i] > kill_ns[victim] && st["state"][i] == static_cast<double>(msg::COMPONENT_RUNNING))
        running = (st["stamp_ns"][i] - kill_ns[victim]) * 1e-9;
    ASSERT_GT(running, 0.0) << victim << " never reported RUNNING again";
    EXPECT_LT(running, 2.0) << victim << ": killed to RUNNING again";
    RecordProperty(victim + "_running_again_s", std::to_string(running));
  }
  const ft::Csv cmd = ft::read_csv(run + "/tracking_command.csv");
  for (std::size_t k = 0; k < kVictims.size(); ++k) {
    const std::string& victim = kVictims[k];
    const double until = k + 1 < kVictims.size() ? kill_ns[kVictims[k + 1]] : 1e30;
    const double s = reconverged_after(cmd, kill_ns[victim], until);
    ASSERT_GE(s, 0.0) << "no convergence after " << victim << " was killed\n" << launcher.output();
    EXPECT_LT(s, k + 1 < kVictims.size() ? kEvery : kLast - 1.0) << victim;
    RecordProperty(victim + "_reconverged_s", std::to_string(s));
  }
  EXPECT_TRUE(std::filesystem::exists(run + "/summary.json"));
  EXPECT_EQ(ft::read_file(run + "/robot_state.csv").back(), '\n');
}

// A closed stdout (`launch … | head -n 3`) and a SIGHUP both end the run cleanly: the base's last
// Drive Direct is zero and summary.json is whole.
TEST(Supervisor, AClosedStdoutAndASighupEndWithAZeroDriveAndASummary) {
  for (const std::string how : {"pipe", "sighup"}) {
    const std::string dir = ft::fresh_dir("end_" + how);
    Devices devices(ft::fresh_dir("dev_" + how));
    const auto args = launch_args(dir + "/run", devices, how == "pipe" ? 4.0 : 60.0);
    int code = -1;
    if (how == "pipe") {
      std::string cmd = "'" + std::string(FACETRACK_BIN) + "'";
      for (const auto& a : args) cmd += " '" + a + "'";
      const std::string script =
          ft::write_file(dir, "pipe.sh", cmd + " | head -n 3 >/dev/null\nexit ${PIPESTATUS[0]}\n");
      code = WEXITSTATUS(std::system(("bash '" + script + "'").c_str()));
    } else {
      ft::Spawned launcher(args);
      ASSERT_TRUE(launcher.read_until("mode=TRACKING")) << launcher.output();
      kill(launcher.pid(), SIGHUP);
      code = launcher.finish();
    }
    EXPECT_EQ(code, 0) << how;
    const auto drives = devices.base.drives();
    ASSERT_FALSE(drives.empty()) << how;
    EXPECT_EQ(drives.back().right_mm_s, 0) << how;
    EXPECT_EQ(drives.back().left_mm_s, 0) << how;
    const std::string summary = ft::read_file(dir + "/run/summary.json");
    EXPECT_NE(summary.find("\"run_mode\": \"launch\""), std::string::npos) << how << summary;
    EXPECT_EQ(summary.substr(summary.size() - 2), "}\n") << how;
  }
}

// Alive but stuck (SIGSTOP): the process's heartbeat stops, and the supervisor reports it, kills
// it and restarts it like a crashed one. A frozen controller: the driver's watchdog stops the
// base meanwhile. A frozen driver can stop nothing itself: within its command_timeout the
// supervisor finds it hung, kills it and writes the zero Drive Direct, and the deployment
// converges again.
TEST(Supervisor, AFrozenProcessIsCaughtKilledAndRestartedAndAFrozenDriverStopsTheBase) {
  const std::string run = ft::fresh_dir("frozen");
  Devices devices(ft::fresh_dir("dev"));
  constexpr double kSettle = 8.0, kEvery = 6.0, kLast = 15.0;
  ft::Spawned launcher(launch_args(run, devices, kSettle + kEvery + kLast));
  ASSERT_TRUE(launcher.read_until("mode=TRACKING")) << launcher.output();
  const auto started = Clock::now();
  const double command_timeout = 0.3;  // scenarios/emulated.yaml's, from sim.yaml
  std::map<std::string, double> frozen_ns;
  const std::vector<std::string> victims{"tracking_controller", "base_tilt_driver"};
  for (std::size_t k = 0; k < victims.size(); ++k) {
    const std::string& victim = victims[k];
    while (since(started) < kSettle + kEvery * static_cast<double>(k))
      ASSERT_TRUE(launcher.read_until("\n")) << launcher.output();
    const pid_t pid = pid_of(victim, run);
    ASSERT_GT(pid, 0) << victim;
    const auto stopped = Clock::now();
    frozen_ns[victim] = static_cast<double>(facetrack::runtime::system_now_ns());
    kill(pid, SIGSTOP);
    ASSERT_TRUE(launcher.read_until("launch: " + victim + ": " + victim + " hung: its loop has not turned for "))
        << launcher.output();
    const double caught = since(stopped);
    ASSERT_TRUE(launcher.read_until("launch: " + victim + " restarted (pid ")) << launcher.output();
    EXPECT_NE(pid_of(victim, run), pid) << victim << " was not replaced";
    RecordProperty(victim + "_caught_s", std::to_string(caught));
    const auto zero = devices.first_drive_after(stopped, true);
    ASSERT_TRUE(zero.has_value()) << "no zero Drive Direct after " << victim << " froze";
    const double zero_s = std::chrono::duration<double>(zero->at - stopped).count();
    RecordProperty(victim + "_zero_drive_after_s", std::to_string(zero_s));
    if (victim == "base_tilt_driver") {
      EXPECT_LE(caught, command_timeout + 0.5);
      EXPECT_LE(zero_s, command_timeout + 0.5) << "the base kept its last Drive Direct for " << zero_s << " s";
    } else {
      EXPECT_LE(caught, 2.0 + 0.5) << "launch.liveness_timeout, 2 s";
      EXPECT_LE(zero_s, command_timeout + 0.05) << "the driver's watchdog";
    }
  }
  EXPECT_EQ(launcher.finish(), 0) << launcher.output();
  EXPECT_NE(launcher.output().find("last error: base_tilt_driver hung: its loop has not turned for"), std::string::npos)
      << "the status line names the hang\n"
      << launcher.output();
  const ft::Csv cmd = ft::read_csv(run + "/tracking_command.csv");
  const double back = reconverged_after(cmd, frozen_ns["base_tilt_driver"], 1e30);
  ASSERT_GE(back, 0.0) << "no convergence after the driver froze\n" << launcher.output();
  EXPECT_LT(back, kLast - 1.0);
  RecordProperty("base_tilt_driver_reconverged_s", std::to_string(back));
}

// A full disk (a small tmpfs the test mounts, then fills while the run goes on): the failed
// write is reported within a second, once per file, on ComponentStatus and in the log; control
// goes on and the devices end at zero; summary.json is whole JSON naming the incomplete files,
// whose rows are whole; launch exits with the data-lost code, 3.
TEST(DiskFull, IsReportedWithinASecondTheSummaryNamesTheIncompleteFilesAndTheExitCodeSaysSo) {
  if (::geteuid() != 0) GTEST_SKIP() << "mounting a tmpfs needs root";
  const std::string mnt = ft::fresh_dir("disk_full") + "/mnt";
  std::filesystem::create_directories(mnt);
  ASSERT_EQ(std::system(("mount -t tmpfs -o size=2m tmpfs '" + mnt + "'").c_str()), 0);
  struct Unmount {
    std::string at;
    ~Unmount() { (void)std::system(("umount -l '" + at + "'").c_str()); }
  } unmount{mnt};
  Devices devices(ft::fresh_dir("dev"));
  const std::string run = mnt + "/run";
  const int domain = ft::test_domain();  // launch_args' domain
  const auto args = launch_args(run, devices, 8.0);
  // A probe on the deployment's domain reads every ComponentStatus.
  facetrack::runtime::RunContext ctx = ft::test_context(domain, facetrack::runtime::ClockMode::Realtime, 0);
  ctx.dds.robot = "emulated";  // scenarios/emulated.yaml's
  facetrack::runtime::Participant probe(ctx.dds, "probe", false);
  std::mutex m;
  std::vector<std::pair<Clock::time_point, msg::ComponentStatus>> statuses;
  facetrack::runtime::Reader<msg::ComponentStatus> reader(probe, [&](const msg::ComponentStatus& st) {
    std::lock_guard<std::mutex> lock(m);
    statuses.emplace_back(Clock::now(), st);
  });
  // A recording on the same disk: it ends at the failed write, says so in one line, exit 3.
  const std::string recording = mnt + "/run.mcap";
  ft::Spawned recorder({"record", ft::config_path("scenarios/emulated.yaml"), "-o", recording, "--set",
                        "domain=" + std::to_string(domain), "--set", "clock=realtime"});
  ASSERT_TRUE(recorder.read_until("recording 7 topics")) << recorder.output();
  ft::Spawned launcher(args);
  ASSERT_TRUE(launcher.read_until("mode=TRACKING")) << launcher.output();
  // Fill what is left of the disk, as another program would.
  const auto full = Clock::now();
  {
    std::FILE* filler = std::fopen((mnt + "/filler").c_str(), "wb");
    ASSERT_NE(filler, nullptr);
    const std::string block(4096, 'x');
    while (std::fwrite(block.data(), 1, block.size(), filler) == block.size() && std::fflush(filler) == 0) {
    }
    std::fclose(filler);
  }
  const int code = launcher.finish();
  EXPECT_EQ(code, 3) << launcher.output();
  EXPECT_EQ(recorder.finish(), 3) << recorder.output();
  EXPECT_NE(recorder.output().find("facetrack: " + recording +
                                   ": cannot write: No space left on device; the recording is incomplete\n"),
            std::string::npos)
      << recorder.output();
  // Reported: the first DEGRADED status naming a file and ENOSPC, within a second of the disk
  // filling (rows reach the disk once a second) and a little more for the report.
  std::optional<double> reported_s;
  std::size_t reports = 0;
  {
    std::lock_guard<std::mutex> lock(m);
    for (const auto& [at, st] : statuses) {
      const std::string why = st.last_error().c_str();
      if (st.state() != msg::COMPONENT_DEGRADED || why.find("No space left on device") == std::string::npos) continue;
      if (!reported_s) reported_s = std::chrono::duration<double>(at - full).count();
    }
  }
  ASSERT_TRUE(reported_s.has_value()) << launcher.output();
  EXPECT_LT(*reported_s, (1.0 + 0.5) * ft::kTimingSlack);
  RecordProperty("reported_after_s", std::to_string(*reported_s));
  {
    std::istringstream lines(launcher.output());
    for (std::string line; std::getline(lines, line);)  // the log's lines, not launch's status lines
      // Its component's line, or the process's own at the end for a failure in the last flush.
      if ((line.find("] [error] ") != std::string::npos || line.find("| facetrack: ") != std::string::npos) &&
          line.find(".csv: recording ended: No space left on device") != std::string::npos)
        ++reports;
  }
  // summary.json: whole JSON, naming the incomplete files, and each named file ends with a row.
  const std::string summary = ft::read_file(run + "/summary.json");
  ASSERT_EQ(summary.substr(summary.size() - 2), "}\n") << summary;
  ASSERT_NE(summary.find("\"incomplete_files\": [{\"file\": \""), std::string::npos) << summary << launcher.output();
  std::size_t named = 0;
  for (std::size_t at = summary.find("{\"file\": \""); at != std::string::npos;
       at = summary.find("{\"file\": \"", at + 1)) {
    const std::size_t from = at + 10, to = summary.find('"', from);
    const std::string file = summary.substr(from, to - from);
    EXPECT_NE(summary.find("\"error\": \"No space left on device\"", to), std::string::npos) << file;
    const std::string text = ft::read_file(run + "/" + file);  // empty when its header never fitted
    EXPECT_TRUE(text.empty() || text.back() == '\n') << file << " ends mid-row";
    ++named;
  }
  EXPECT_GE(named, 3u);
  EXPECT_EQ(reports, named) << "each file reported once, in the log\n" << launcher.output();
  EXPECT_NE(launcher.output().find("launch: status: "), std::string::npos);
  // Control went on to the end, and the devices end at zero.
  EXPECT_NE(launcher.output().find("stopped: zero speeds written to"), std::string::npos) << launcher.output();
  const auto drives = devices.base.drives();
  ASSERT_FALSE(drives.empty());
  EXPECT_EQ(drives.back().left_mm_s, 0);
  EXPECT_EQ(drives.back().right_mm_s, 0);
}

// launch's status line says what is wrong now: an unplugged base is the driver's last error
// while it lasts, and "-" again once the driver has reconnected.
TEST(Supervisor, AStatusLineClearsAnErrorOnceItHasCleared) {
  const std::string run = ft::fresh_dir("cleared");
  Devices devices(ft::fresh_dir("dev"));
  ft::Spawned launcher(launch_args(run, devices, 12.0));
  ASSERT_TRUE(launcher.read_until("mode=TRACKING")) << launcher.output();
  devices.base.unplug();
  ASSERT_TRUE(launcher.read_until("launch: status: base_tilt_driver up (pid ")) << launcher.output();
  ASSERT_TRUE(launcher.read_until("restarts 0, last error: Create 2 on ")) << launcher.output();
  devices.base.replug();
  ASSERT_TRUE(launcher.read_until("device fault cleared")) << launcher.output();
  // The next status line of the driver.
  ASSERT_TRUE(launcher.read_until("launch: status: base_tilt_driver up (pid ")) << launcher.output();
  const std::string& out = launcher.output();
  const std::size_t line = out.rfind("launch: status: base_tilt_driver up (pid ");
  const std::string status = out.substr(line, out.find('\n', line) - line);
  EXPECT_NE(status.find(", restarts 0, last error: -"), std::string::npos) << status;
  EXPECT_EQ(launcher.finish(), 0) << launcher.output();
}

// A driver that wakes from a stall (SIGSTOP, then SIGCONT, shorter than its deadline) publishes
// one fresh RobotState, not the backlog of the ticks it slept through.
TEST(Stall, ADriverWakingFromAStallPublishesOneFreshStateNotABacklog) {
  const int domain = ft::test_domain();
  const std::string dir = ft::fresh_dir("stall");
  ft::Spawned driver({"run", ft::config_path("sim.yaml"), "--only", "base_tilt_driver", "--run-dir", dir, "--set",
                      "domain=" + std::to_string(domain), "--set", "clock=realtime", "--set", "duration=30"});
  facetrack::runtime::RunContext ctx = ft::test_context(domain, facetrack::runtime::ClockMode::Realtime, 0);
  ctx.dds.robot = "sim_robot";
  facetrack::runtime::Participant probe(ctx.dds, "probe", false);
  std::mutex m;
  std::vector<Clock::time_point> received;
  facetrack::runtime::Reader<msg::RobotState> reader(probe, [&](const msg::RobotState&) {
    std::lock_guard<std::mutex> lock(m);
    received.push_back(Clock::now());
  });
  auto count = [&] {
    std::lock_guard<std::mutex> lock(m);
    return received.size();
  };
  for (const auto until = Clock::now() + std::chrono::seconds(20); count() < 50 && Clock::now() < until;)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // the driver's own pace: 50 Hz
  ASSERT_GE(count(), 50u) << driver.output();
  kill(driver.pid(), SIGSTOP);
  std::this_thread::sleep_for(std::chrono::milliseconds(250));  // the stall: 12 ticks of 20 ms
  const auto resumed = Clock::now();
  kill(driver.pid(), SIGCONT);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  std::size_t burst = 0;
  {
    std::lock_guard<std::mutex> lock(m);
    for (const auto& t : received)
      if (t >= resumed && t < resumed + std::chrono::milliseconds(15)) ++burst;
  }
  EXPECT_LE(burst, 2u) << "RobotStates within 15 ms of waking (50 Hz: one is due)";
  RecordProperty("states_within_15_ms_of_waking", std::to_string(burst));
  kill(driver.pid(), SIGTERM);
  EXPECT_EQ(driver.finish(), 0) << driver.output();
}

}  // namespace

// The whole hardware path against the Create 2 and Dynamixel emulators on real pseudo-terminals:
// the static person reached through the devices, the driver stopping the robot on its own when
// the controller is killed, and a device unplugged and plugged back in.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <mutex>

#include "dds_support.h"
#include "emulated_devices.h"
#include "facetrack/base_tilt_driver/node.h"
#include "facetrack/emulators/create2_emulator.h"
#include "facetrack/emulators/dynamixel_emulator.h"
#include "spawn.h"
#include "test_support.h"

namespace ft = facetrack::test;
namespace em = facetrack::emulators;
namespace rt = facetrack::runtime;
namespace msg = facetrack::msg;
namespace dx = facetrack::base_tilt_driver::dynamixel;

namespace {

using Devices = ft::EmulatedDevices;

std::string emulated() { return ft::config_path("scenarios/emulated.yaml"); }

TEST(EmulatedHardware, StaticPersonIsReachedThroughBothDevices) {
  const std::string dir = ft::fresh_dir("run");
  Devices devices(ft::fresh_dir("dev"));
  std::vector<std::string> extra{"components.base_tilt_driver.create2.port=" + devices.base.port(),
                                 "components.base_tilt_driver.dynamixel.port=" + devices.tilt.port(), "duration=25"};
  const std::string run = ft::run_config("launch", emulated(), "launched", extra);
  const ft::Csv cmd = ft::read_csv(run + "/tracking_command.csv");
  ASSERT_GT(cmd.rows, 600u);
  std::size_t first = 0;  // real time: the first frames may come before the first RobotState
  while (first < cmd.rows && cmd["mode"][first] != 1.0) ++first;
  ASSERT_LT(first, 30u);
  EXPECT_GE(std::abs(cmd["x_e"][first]), 30.0);
  // Real time through quantized devices settles into a limit cycle of about ±0.5 px; judge the
  // median over the last second, so one late frame on a loaded machine does not decide.
  for (const char* e : {"x_e", "y_e", "d_e"}) {
    std::vector<double> last;
    for (std::size_t i = cmd.rows - 30; i < cmd.rows; ++i) last.push_back(std::abs(cmd[e][i]));
    std::sort(last.begin(), last.end());
    EXPECT_LT(last[last.size() / 2], 1.0) << e << ": median |error| over the last second";
    RecordProperty(std::string("median_abs_") + e, std::to_string(last[last.size() / 2]));
  }
  // The quantizer's grid is the devices' own: ε from the Create 2's 1 mm/s units and the servo's
  // 0.229 rpm.
  const ft::Csv wheel = ft::read_csv(run + "/wheel_command.csv");
  std::size_t moving = 0;
  for (std::size_t i = 0; i < wheel.rows; ++i) {
    ASSERT_NEAR(wheel["v_left"][i], wheel["left_steps"][i] * 0.001, 1e-12) << i;
    ASSERT_NEAR(wheel["w_t"][i], wheel["tilt_steps"][i] * dx::kVelocityUnit, 1e-12) << i;
    if (wheel["left_steps"][i] != 0.0) ++moving;
  }
  EXPECT_GT(moving, 10u);
  const ft::Csv state = ft::read_csv(run + "/robot_state.csv");
  EXPECT_GT(state.rows, 50u * 20u) << "RobotState at 50 Hz";
  // The driver has exited: the servo's own Bus Watchdog, armed by the driver, stopped it.
  EXPECT_TRUE(devices.tilt.wait_for_trip(std::chrono::seconds(2)));
  EXPECT_EQ(devices.tilt.reg32(dx::kGoalVelocity), 0);
}

// A WheelCommand goes to the base when it arrives, not at the driver's next tick: with ticks a
// second apart (rate 1 Hz), each of five commands reaches the emulated Create 2 within 100 ms of
// being written, and the watchdog still zeroes the base command_timeout (0.3 s) after the last.
TEST(EmulatedHardware, ACommandReachesTheBaseOnArrivalNotAtTheNextTick) {
  Devices devices(ft::fresh_dir("dev"));
  const int domain = ft::test_domain();
  // The servo's bus watchdog (100 ms) would trip between 1 Hz ticks: the tilt is the sim one.
  const std::vector<std::string> args{"run",       emulated(),
                                      "--only",    "base_tilt_driver",
                                      "--run-dir", ft::fresh_dir("run"),
                                      "--set",     "domain=" + std::to_string(domain),
                                      "--set",     "duration=60",
                                      "--set",     "components.base_tilt_driver.rate=1",
                                      "--set",     "components.base_tilt_driver.tilt=sim",
                                      "--set",     "components.base_tilt_driver.create2.port=" + devices.base.port()};
  ft::Spawned driver(args);
  rt::RunContext ctx = ft::test_context(domain, rt::ClockMode::Realtime, 0);
  ctx.dds.robot = "emulated";
  rt::Participant test(ctx.dds, "quantizer_stand_in", false);
  rt::Writer<msg::WheelCommand> writer(test);
  ASSERT_TRUE(writer.wait_for_readers(1, std::chrono::seconds(20))) << driver.output();
  std::chrono::steady_clock::time_point last;
  // The first sample after matching can wait for the reliable protocol's first heartbeat: it is
  // not timed.
  for (int i = -1; i < 5; ++i) {
    const int mm_s = 50 + 10 * i;  // steps the accel limit allows (4 m/s^2) in a few ms
    msg::WheelCommand c;
    c.stamp_ns(rt::system_now_ns());
    c.seq(static_cast<std::uint32_t>(i + 1));
    c.v_left(mm_s * 1e-3);
    c.v_right(mm_s * 1e-3);
    last = std::chrono::steady_clock::now();
    writer.write(c);
    ASSERT_TRUE(devices.base.wait_for_drive(mm_s, mm_s, std::chrono::seconds(3)))
        << "command " << i << "; the base got: " << devices.base.log_csv();
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - last).count();
    if (i < 0) continue;
    EXPECT_LT(ms, 100.0) << "command " << i << " reached the base after " << ms << " ms (ticks are 1 s apart)";
    RecordProperty("command_" + std::to_string(i) + "_ms", std::to_string(ms));
  }
  const auto zero = devices.first_drive_after(last, true);
  ASSERT_TRUE(zero.has_value()) << "the watchdog sent no zero";
  const double after = std::chrono::duration<double>(zero->at - last).count();
  EXPECT_GT(after, 0.25) << "zeroed before command_timeout";
  EXPECT_LT(after, 0.4) << "zeroed " << after << " s after the last command (command_timeout 0.3 s)";
  kill(driver.pid(), SIGTERM);
  EXPECT_EQ(driver.finish(), 0) << driver.output();
}

// The controller dies (SIGKILL): measured from the bytes the devices receive, the base gets a zero
// Drive Direct and the tilt a zero Goal Velocity within command_timeout + 50 ms.
TEST(EmulatedHardware, DriverStopsTheRobotWhenTheControllerIsKilled) {
  const std::string run = ft::fresh_dir("run");
  Devices devices(ft::fresh_dir("dev"));
  std::vector<std::unique_ptr<ft::Spawned>> procs;
  for (const char* name : {"base_tilt_driver", "quantizer_robust_law", "camera_face_detector", "tracking_controller"}) {
    std::vector<std::string> args{"run",   emulated(),           "--only", name,         "--run-dir", run,
                                  "--set", ft::domain_setting(), "--set",  "duration=60"};
    for (const auto& o : devices.overrides()) args.push_back(o);
    procs.push_back(std::make_unique<ft::Spawned>(args));
  }
  ft::Spawned& controller = *procs.back();
  ASSERT_TRUE(controller.read_until("mode=TRACKING")) << controller.output();
  ASSERT_TRUE(controller.read_until("t=   2.")) << controller.output();  // moving for a while
  EXPECT_EQ(devices.tilt.reg8(dx::kBusWatchdog), 5) << "the Bus Watchdog is armed";
  devices.base.inject_garbage(500);  // a noisy link: counted and skipped, never a crash
  devices.base.corrupt_next_frame();
  const auto killed = std::chrono::steady_clock::now();
  kill(controller.pid(), SIGKILL);
  ASSERT_TRUE(devices.base.wait_for_drive(0, 0, std::chrono::seconds(5)));
  ASSERT_TRUE(devices.tilt.wait_for_goal(0, std::chrono::seconds(5)));
  auto first_zero_drive = std::chrono::steady_clock::time_point::max();
  for (const auto& d : devices.base.drives())
    if (d.at >= killed && d.right_mm_s == 0 && d.left_mm_s == 0) {
      first_zero_drive = d.at;
      break;
    }
  auto first_zero_goal = std::chrono::steady_clock::time_point::max();
  for (const auto& g : devices.tilt.goal_writes())
    if (g.at >= killed && g.value == 0) {
      first_zero_goal = g.at;
      break;
    }
  const double base_s = std::chrono::duration<double>(first_zero_drive - killed).count();
  const double tilt_s = std::chrono::duration<double>(first_zero_goal - killed).count();
  EXPECT_LE(base_s, 0.3 + 0.05) << "zero Drive Direct after " << base_s << " s";
  EXPECT_LE(tilt_s, 0.3 + 0.05) << "zero Goal Velocity after " << tilt_s << " s";
  RecordProperty("zero_drive_after_s", std::to_string(base_s));
  RecordProperty("zero_goal_after_s", std::to_string(tilt_s));
  for (auto& p : procs) kill(p->pid(), SIGTERM);
  EXPECT_EQ(procs.front()->finish(), 0) << procs.front()->output();
  const ft::Csv status = ft::read_csv(run + "/component_status_base_tilt_driver.csv");
  EXPECT_GT(status["device_errors"].back(), 0.0) << "garbled bytes are counted in ComponentStatus";
}

// Bad hardware set-up is refused at start: one line naming the port and the device, exit code 2.
struct BadDevice {
  const char* name;
  std::vector<std::string> sets;  // {PORT} is the base emulator's port, {SERVO} the servo's
  std::string expected;           // {PORT}/{SERVO} likewise
};
// Names the case in gtest's messages (ctest names carry no values: NO_PRETTY_VALUES).
void PrintTo(const BadDevice& c, std::ostream* os) { *os << c.name; }

class HardwareRefused : public ::testing::TestWithParam<BadDevice> {};

TEST_P(HardwareRefused, WithOneLineAndExitCode2) {
  Devices devices(ft::fresh_dir("dev"));
  devices.tilt.set_mute(std::string(GetParam().name) == "servo_silent");
  auto fill = [&](std::string s) {
    for (const auto& [key, value] :
         {std::pair<std::string, std::string>{"{PORT}", devices.base.port()}, {"{SERVO}", devices.tilt.port()}})
      for (auto at = s.find(key); at != std::string::npos; at = s.find(key)) s.replace(at, key.size(), value);
    return s;
  };
  std::vector<std::string> args{"run", emulated(), "--only", "base_tilt_driver", "--set", ft::domain_setting()};
  for (const auto& o : devices.overrides()) args.push_back(o);
  for (const auto& s : GetParam().sets) {
    args.push_back("--set");
    args.push_back(fill(s));
  }
  const ft::ProcessResult r = ft::run_facetrack(args, 60);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(r.output, "facetrack: " + fill(GetParam().expected) + "\n");
}

INSTANTIATE_TEST_SUITE_P(
    Kinds, HardwareRefused,
    ::testing::Values(
        BadDevice{"missing_port",
                  {"components.base_tilt_driver.create2.port=/nonexistent/ttyUSB9"},
                  "/nonexistent/ttyUSB9: Create 2 base: no such serial port"},
        BadDevice{"wrong_baud",
                  {"components.base_tilt_driver.create2.baud=12345"},
                  "{PORT}: Create 2 base: unsupported baud rate 12345"},
        BadDevice{"base_wrong_baud",
                  {"components.base_tilt_driver.create2.baud=9600"},
                  "{PORT}: Create 2 base: no sensor stream within 1000 ms (powered on, and at 9600 baud?)"},
        BadDevice{"servo_wrong_baud",
                  {"components.base_tilt_driver.dynamixel.baud=1000000"},
                  "{SERVO}: Dynamixel ID 1: no answer to Ping at 1000000 baud (wrong ID or baud rate?)"},
        BadDevice{
            "servo_silent", {}, "{SERVO}: Dynamixel ID 1: no answer to Ping at 57600 baud (wrong ID or baud rate?)"},
        BadDevice{"servo_wrong_id",
                  {"components.base_tilt_driver.dynamixel.id=7"},
                  "{SERVO}: Dynamixel ID 7: no answer to Ping at 57600 baud (wrong ID or baud rate?)"},
        BadDevice{"not_a_serial_port",
                  {"components.base_tilt_driver.create2.port=/dev/null"},
                  "/dev/null: Create 2 base: not a serial port: Inappropriate ioctl for device"}),
    [](const auto& case_info) { return std::string(case_info.param.name); });

// Permission denied needs a user other than root: the pty belongs to root, mode 620.
TEST(HardwareRefused, PermissionDeniedNamesThePortAndTheFix) {
  if (geteuid() != 0 || system("command -v runuser >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "needs root and runuser to try the port as another user";
  Devices devices(ft::fresh_dir("dev"));
  const std::string slave = std::filesystem::read_symlink(devices.base.port()).string();
  // nobody may not be able to enter the checkout (a clone in a private temporary folder): give it
  // its own copy of the binary and the configs, in a folder anyone can read.
  namespace fs = std::filesystem;
  const fs::path mine = fs::temp_directory_path() / "facetrack-tests-nobody";
  fs::remove_all(mine);
  fs::create_directories(mine / "run");
  fs::copy_file(FACETRACK_BIN, mine / "facetrack");
  fs::copy(ft::source_dir() + "/config", mine / "config", fs::copy_options::recursive);
  for (const auto& e : fs::recursive_directory_iterator(mine))
    fs::permissions(e.path(), fs::perms::others_read | fs::perms::group_read | fs::perms::owner_read,
                    fs::perm_options::add);
  for (const fs::path& d : {mine, mine / "config", mine / "config" / "scenarios", mine / "run"})
    fs::permissions(d, fs::perms::all, fs::perm_options::add);
  fs::permissions(mine / "facetrack", fs::perms::others_exec, fs::perm_options::add);
  const std::string cmd = "runuser -u nobody -- " + (mine / "facetrack").string() + " run " +
                          (mine / "config" / "scenarios" / "emulated.yaml").string() +
                          " --only base_tilt_driver --set " + ft::domain_setting() +
                          " --set components.base_tilt_driver.create2.port=" + slave + " --run-dir " +
                          (mine / "run" / "r").string() + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p) != nullptr) out += buf;
  const int status = pclose(p);
  EXPECT_EQ(WEXITSTATUS(status), 2) << out;
  EXPECT_EQ(out, "facetrack: " + slave + ": Create 2 base: permission denied (is the user in the dialout group?)\n");
}

// The base's USB adapter is pulled and put back: FAULT with zero speeds, reconnection without a
// restart, and no motion until a fresh command; the stale one is never acted on.
TEST(EmulatedHardware, UnpluggedBaseFaultsReconnectsAndWaitsForAFreshCommand) {
  Devices devices(ft::fresh_dir("dev"));
  const rt::RunContext ctx = ft::test_context(ft::test_domain(), rt::ClockMode::Realtime, 0);
  // command_timeout long: this test is about the reconnection, not the watchdog.
  auto config = ft::config_from_yaml<facetrack::base_tilt_driver::DriverConfig>(
      "base: create2\ntilt: dynamixel\ncommand_timeout: 5.0\ncreate2:\n  port: " + devices.base.port() +
      "\ndynamixel:\n  port: " + devices.tilt.port() + "\n");
  config.context.wheel_base = 0.235;
  auto node = rt::make_component<facetrack::base_tilt_driver::BaseTiltDriverNode>(ctx, config);
  rt::Participant test(ctx.dds, "test", false);
  ft::Probe<msg::RobotState> states(test);
  rt::Writer<msg::WheelCommand> writer(test);
  node->start();
  ASSERT_TRUE(writer.wait_for_readers(1, std::chrono::milliseconds(20000)));
  auto send = [&](std::uint32_t seq) {
    msg::WheelCommand c;
    c.seq(seq);
    c.stamp_ns(rt::system_now_ns());
    c.v_left(0.1);
    c.v_right(0.1);
    writer.write(c);
  };
  send(1);
  ASSERT_TRUE(devices.base.wait_for_drive(100, 100, std::chrono::seconds(10)));

  devices.base.unplug();
  ASSERT_TRUE(states.wait([](const auto& s) { return !s.empty() && s.back().status() == msg::DRIVER_FAULT; }));
  EXPECT_EQ(states.samples.back().v(), 0.0);
  EXPECT_EQ(node->state(), msg::COMPONENT_DEGRADED);
  EXPECT_NE(node->last_error().find(devices.base.port()), std::string::npos) << node->last_error();
  const std::size_t before_replug = devices.base.drives().size();
  devices.base.replug();
  ASSERT_TRUE(devices.base.wait_for_mode(2, std::chrono::seconds(10))) << "the driver did not reconnect";
  ASSERT_TRUE(states.wait([](const auto& s) { return !s.empty() && s.back().status() == msg::DRIVER_IDLE; }));
  EXPECT_EQ(node->state(), msg::COMPONENT_RUNNING) << "the device is back";
  EXPECT_EQ(node->last_error(), "") << "a fault that has cleared is no longer the last error";
  // Half a second of RobotState after the reconnection: nothing moves on the old command.
  const std::size_t seen = states.samples.size();
  ASSERT_TRUE(states.wait([&](const auto& s) { return s.size() >= seen + 25; }));
  const auto drives = devices.base.drives();
  ASSERT_GT(drives.size(), before_replug) << "the reconnection must stop the base explicitly";
  for (std::size_t i = before_replug; i < drives.size(); ++i) {
    EXPECT_EQ(drives[i].right_mm_s, 0) << "moved on a stale command";
    EXPECT_EQ(drives[i].left_mm_s, 0) << "moved on a stale command";
  }
  EXPECT_EQ(states.samples.back().v(), 0.0);
  send(2);  // a fresh command: the robot moves again
  ASSERT_TRUE(devices.base.wait_for_drive(100, 100, std::chrono::seconds(10)));
  node->request_stop();
  node->join();
  EXPECT_TRUE(devices.base.wait_for_drive(0, 0, std::chrono::seconds(5))) << "stopped on exit";
}

}  // namespace

// Bad config is refused at start with exit code 2 and one line naming the file, the key and the
// rule; nothing starts (no run folder, no DDS). Each kind of bad input is a case.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "test_support.h"

namespace ft = facetrack::test;

namespace {

struct BadConfig {
  const char* name;
  std::vector<std::pair<std::string, std::string>> edits;  // line replacements in sim.yaml
  std::string marker;    // the offending line starts with this; "" when the key is absent
  std::string expected;  // after "<file>:<line>:", or after "<file>:" when marker is ""
};
// Names the case in gtest's messages (ctest names carry no values: NO_PRETTY_VALUES).
void PrintTo(const BadConfig& c, std::ostream* os) { *os << c.name; }

// Runs facetrack with `args`, which must be refused with exit code 2; returns what it printed.
std::string refused(const std::vector<std::string>& args) {
  const ft::ProcessResult r = ft::run_facetrack(args, 30);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  return r.output;
}

using ft::line_of;

class ConfigRefused : public ::testing::TestWithParam<BadConfig> {};

TEST_P(ConfigRefused, WithOneLineNamingFileKeyAndRule) {
  const std::string dir = ft::fresh_dir("cfg");
  const std::string text = ft::sim_config_with(GetParam().edits);
  const std::string file = ft::write_file(dir, "bad.yaml", text);
  std::string where = file + ":";
  if (!GetParam().marker.empty()) {
    const int line = line_of(text, GetParam().marker);
    ASSERT_GT(line, 0) << GetParam().marker;
    where += std::to_string(line) + ":";
  }
  EXPECT_EQ(refused({"run", file, "--run-dir", dir + "/run"}), "facetrack: " + where + GetParam().expected + "\n");
  EXPECT_FALSE(std::filesystem::exists(dir + "/run")) << "nothing may start on a bad config";
}

INSTANTIATE_TEST_SUITE_P(
    Kinds, ConfigRefused,
    ::testing::Values(
        BadConfig{"unknown_top_key",
                  {{"duration:", "duration: 30.0\ndurration: 3"}},
                  "durration:",
                  " durration: unknown key"},
        BadConfig{"unknown_nested_key",
                  {{"    si_threshold:", "    si_threshhold: 30"}},
                  "    si_threshhold:",
                  " components.tracking_controller.si_threshhold: unknown key"},
        BadConfig{"missing_robot", {{"robot:", ""}}, "", " robot: required key is missing"},
        BadConfig{"driver_slower_than_the_servos_watchdog",
                  {{"    tilt: sim", "    tilt: dynamixel"}, {"    rate: 50.0", "    rate: 10.0"}},
                  "    rate: 10.0",
                  " components.base_tilt_driver.rate: must be at least 20 Hz with the dynamixel device: it stops "
                  "by itself unless written every 100 ms"},
        BadConfig{"missing_component",
                  {{"  quantizer_robust_law:", "  quantizer_unused:"}},
                  "",
                  " components.quantizer_robust_law: required key is missing"},
        BadConfig{"wrong_type_number", {{"  fx:", "  fx: fast"}}, "  fx:", " camera.fx: must be a number, got 'fast'"},
        BadConfig{
            "wrong_type_integer", {{"domain:", "domain: 1.5"}}, "domain:", " domain: must be an integer, got '1.5'"},
        BadConfig{"wrong_type_list",
                  {{"    rho:", "    rho: 0.1"}},
                  "    rho:",
                  " components.tracking_controller.rho: must be a list of 3 numbers, got '0.1'"},
        BadConfig{"wrong_choice",
                  {{"clock:", "clock: sometimes"}},
                  "clock:",
                  " clock: must be one of lockstep, realtime, got 'sometimes'"},
        BadConfig{"focal_length_zero", {{"  fx:", "  fx: 0"}}, "  fx:", " camera.fx: must be > 0, got 0"},
        BadConfig{"focal_length_negative", {{"  fy:", "  fy: -312"}}, "  fy:", " camera.fy: must be > 0, got -312"},
        BadConfig{"wheel_base_zero",
                  {{"  wheel_base:", "  wheel_base: 0"}},
                  "  wheel_base:",
                  " geometry.wheel_base: must be > 0, got 0"},
        BadConfig{"rho_negative",
                  {{"    rho:", "    rho: [0.1, -0.25, 0.05]"}},
                  "    rho:",
                  " components.tracking_controller.rho[1]: must be > 0, got -0.25"},
        BadConfig{
            "domain_out_of_range", {{"domain:", "domain: 300"}}, "domain:", " domain: must be in [0, 232], got 300"},
        BadConfig{"timeout_zero",
                  {{"    command_timeout:", "    command_timeout: 0"}},
                  "    command_timeout:",
                  " components.base_tilt_driver.command_timeout: must be > 0, got 0"},
        BadConfig{"bad_robot_name",
                  {{"robot:", "robot: my/robot"}},
                  "robot:",
                  " robot: must be 1 to 32 letters, digits or '_', got 'my/robot'"},
        BadConfig{"epsilon_zero",
                  {{"    wheel_step:", "    wheel_step: 0"}},
                  "    wheel_step:",
                  " components.quantizer_robust_law.wheel_step: must be > 0, got 0"},
        BadConfig{"epsilon_negative",
                  {{"    tilt_step:", "    tilt_step: -0.028"}},
                  "    tilt_step:",
                  " components.quantizer_robust_law.tilt_step: must be > 0, got -0.028"},
        BadConfig{"limit_zero",
                  {{"      w_max:", "      w_max: 0"}},
                  "      w_max:",
                  " components.tracking_controller.limits.w_max: must be > 0, got 0"},
        BadConfig{"accel_negative",
                  {{"      accel:", "      accel: [1.0, -3.0, 3.0]"}},
                  "      accel:",
                  " components.tracking_controller.limits.accel[1]: must be > 0, got -3"},
        BadConfig{"si_threshold_negative",
                  {{"    si_threshold:", "    si_threshold: -1"}},
                  "    si_threshold:",
                  " components.tracking_controller.si_threshold: must be >= 0, got -1"},
        BadConfig{"hysteresis_negative",
                  {{"    si_hysteresis:", "    si_hysteresis: -5"}},
                  "    si_hysteresis:",
                  " components.tracking_controller.si_hysteresis: must be >= 0, got -5"},
        BadConfig{"v_max_over_wheels",
                  {{"      v_max:", "      v_max: 0.5"}},
                  "      v_max:",
                  " components.tracking_controller.limits.v_max: must be <= quantizer_robust_law.wheel_speed_max - "
                  "wheel_step (0.490000)"},
        BadConfig{"robust_mode_unknown",
                  {{"    mode: none", "    mode: magic"}},
                  "    mode:",
                  " components.quantizer_robust_law.mode: must be one of none, round, robust, got 'magic'"},
        BadConfig{
            "waypoints_not_rows",
            {{"      motion: static", "      motion: waypoints"}, {"      waypoints:", "      waypoints: [1, 2]"}},
            "      waypoints:",
            " components.camera_face_detector.person.waypoints[0]: must be a list of rows of 4 numbers"},
        BadConfig{"waypoints_missing",
                  {{"      motion: static", "      motion: waypoints"}},
                  "      waypoints:",
                  " components.camera_face_detector.person.waypoints: motion waypoints needs at least one waypoint [t, "
                  "x, y, z]"},
        BadConfig{"brightness_zero",
                  {{"      brightness:", "      brightness: 0"}},
                  "      brightness:",
                  " components.camera_face_detector.render.brightness: must be in [0.05, 4], got 0"},
        BadConfig{"flow_not_boolean",
                  {{"        flow:", "        flow: maybe"}},
                  "        flow:",
                  " components.camera_face_detector.detector.tracker.flow: must be true or false, got 'maybe'"},
        BadConfig{"redetect_every_zero",
                  {{"        redetect_every:", "        redetect_every: 0"}},
                  "        redetect_every:",
                  " components.camera_face_detector.detector.tracker.redetect_every: must be in [1, 1000], got 0"},
        BadConfig{"missing_profile_file",
                  {{"  profile:", "  profile: /nonexistent/profile.xml"}},
                  "  profile:",
                  " dds.profile: file not found: /nonexistent/profile.xml"}),
    [](const auto& case_info) { return std::string(case_info.param.name); });

TEST(ConfigRefused, SetOverridesAreCheckedAndNamed) {
  const std::string cfg = ft::config_path("sim.yaml");
  EXPECT_EQ(refused({"run", cfg, "--set", "camera.fx=-1"}), "facetrack: --set camera.fx: must be > 0, got -1\n");
  EXPECT_EQ(refused({"run", cfg, "--set", "camera.fxx=1"}), "facetrack: --set camera.fxx: unknown key\n");
  EXPECT_EQ(refused({"run", cfg, "--set", "camera.fx"}), "facetrack: --set camera.fx: expected key.path=value\n");
}

// Intrinsics from an OpenCV calibration file (camera_matrix, image size) instead of the config.
TEST(Calibration, IntrinsicsComeFromTheFileAndClashesAreRefused) {
  const std::string dir = ft::fresh_dir("cal");
  ft::write_file(dir, "cam.yaml",
                 "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n"
                 "   rows: 3\n   cols: 3\n   dt: d\n   data: [ 600., 0., 330., 0., 610., 235., 0., 0., 1. ]\n");
  const std::string base = ft::write_file(dir, "base.yaml", ft::sim_config_with({}));
  const std::string ok = ft::write_file(dir, "ok.yaml",
                                        "extends: base.yaml\ncamera:\n  fx: null\n  fy: null\n  cx: null\n  cy: null\n"
                                        "  width: null\n  height: null\n  calibration: cam.yaml\nduration: 1\n");
  ft::ProcessResult r = ft::run_facetrack({"run", ok, "--run-dir", dir + "/run", "--set", ft::domain_setting()}, 60);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const ft::Csv obs = ft::read_csv(dir + "/run/face_observation.csv");
  // The person 1.5 m ahead, 20 cm left: x_i = -f_x x_c / z_c with the file's f_x = 600.
  EXPECT_NEAR(obs["x_i"].front(), -600.0 * 0.2 / 1.5, 1e-6);
  const std::string clash = ft::write_file(dir, "clash.yaml", "extends: base.yaml\ncamera:\n  calibration: cam.yaml\n");
  EXPECT_EQ(refused({"run", clash}),
            "facetrack: " + base + ":26: camera.fx: is set by the calibration file " + dir + "/cam.yaml; remove it\n");
  const std::string missing =
      ft::write_file(dir, "missing.yaml", "extends: base.yaml\ncamera:\n  calibration: none.yaml\n");
  EXPECT_EQ(refused({"run", missing}), "facetrack: " + missing +
                                           ":3: camera.calibration: cannot read the OpenCV calibration file " + dir +
                                           "/none.yaml\n");
}

// A scenario file that extends another: errors name the file the key is in.
TEST(ConfigRefused, ExtendsNamesTheFileOfTheKey) {
  const std::string dir = ft::fresh_dir("cfg");
  const std::string base = ft::write_file(dir, "base.yaml", ft::sim_config_with({{"  fy:", "  fy: -1"}}));
  const std::string child = ft::write_file(dir, "child.yaml", "extends: base.yaml\nduration: 5\nbogus: 1\n");
  EXPECT_EQ(refused({"run", child}), "facetrack: " + base + ":27: camera.fy: must be > 0, got -1\n");
  const std::string good_base = ft::write_file(dir, "good.yaml", ft::sim_config_with({}));
  const std::string child2 = ft::write_file(dir, "child2.yaml", "extends: good.yaml\nduration: 5\nbogus: 1\n");
  EXPECT_EQ(refused({"run", child2}), "facetrack: " + child2 + ":3: bogus: unknown key\n");
  const std::string orphan = ft::write_file(dir, "orphan.yaml", "extends: nowhere.yaml\n");
  EXPECT_EQ(refused({"run", orphan}),
            "facetrack: " + orphan + ":1: extends: file not found: " + dir + "/nowhere.yaml\n");
  const std::string loop = ft::write_file(dir, "loop.yaml", "extends: loop.yaml\n");
  const std::string cycle = refused({"run", loop});
  EXPECT_NE(cycle.find("more than 8 files deep (a cycle?)"), std::string::npos) << cycle;
}

TEST(ConfigRefused, MissingOrBrokenFile) {
  const std::string dir = ft::fresh_dir("cfg");
  EXPECT_EQ(refused({"run", dir + "/absent.yaml"}), "facetrack: " + dir + "/absent.yaml: cannot open config file\n");
  const std::string broken = ft::write_file(dir, "broken.yaml", "robot: [unclosed\n");
  const std::string yaml = refused({"run", broken});
  EXPECT_EQ(yaml.rfind("facetrack: " + broken + ":", 0), 0u) << yaml;
  EXPECT_NE(yaml.find("not valid YAML"), std::string::npos) << yaml;
}

struct BadCli {
  const char* name;
  std::vector<std::string> args;
  std::string expected;
};
// Names the case in gtest's messages (ctest names carry no values: NO_PRETTY_VALUES).
void PrintTo(const BadCli& c, std::ostream* os) { *os << c.name; }

class CommandLineRefused : public ::testing::TestWithParam<BadCli> {};

TEST_P(CommandLineRefused, WithOneLineAndExitCode2) {
  std::vector<std::string> args = GetParam().args;
  for (auto& a : args)
    if (a == "CONFIG") a = ft::config_path("sim.yaml");
  EXPECT_EQ(refused(args), "facetrack: " + GetParam().expected + "\n");
}

INSTANTIATE_TEST_SUITE_P(
    Kinds, CommandLineRefused,
    ::testing::Values(
        BadCli{"no_command", {}, "missing command (see facetrack --help)"},
        BadCli{"unknown_command", {"fly"}, "unknown command 'fly' (see facetrack --help)"},
        BadCli{"no_config", {"run"}, "missing CONFIG (see facetrack run --help)"},
        BadCli{
            "unknown_option", {"launch", "CONFIG", "--fast"}, "unknown option '--fast' (see facetrack launch --help)"},
        BadCli{"only_unknown",
               {"run", "CONFIG", "--only", "camera"},
               "--only: unknown component 'camera' (base_tilt_driver, quantizer_robust_law, "
               "tracking_controller, camera_face_detector)"},
        BadCli{"only_without_value", {"run", "CONFIG", "--only"}, "--only needs a value"},
        BadCli{"append_on_launch",
               {"launch", "CONFIG", "--append"},
               "unknown option '--append' (see facetrack launch --help)"},
        BadCli{"launch_only_unknown",
               {"launch", "CONFIG", "--only", "tracking_controler"},
               "--only: unknown component 'tracking_controler' (base_tilt_driver, quantizer_robust_law, "
               "tracking_controller, camera_face_detector)"},
        BadCli{"config_unknown_action", {"config", "list", "CONFIG"}, "config: unknown action 'list' (show)"},
        BadCli{"config_show_without_config", {"config", "show"}, "missing CONFIG (see facetrack config show --help)"},
        BadCli{
            "emulate_unknown_device", {"emulate", "roomba"}, "emulate: unknown device 'roomba' (create2, dynamixel)"},
        BadCli{"two_configs",
               {"run", "CONFIG", "other.yaml"},
               "unexpected argument 'other.yaml' (see facetrack run --help)"}),
    [](const auto& case_info) { return std::string(case_info.param.name); });

TEST(Report, RefusesWhatIsNotARunFolder) {
  const std::string dir = ft::fresh_dir("report");
  EXPECT_EQ(refused({"report", dir + "/absent"}), "facetrack: " + dir + "/absent: not a folder\n");
  EXPECT_EQ(refused({"report", dir}),
            "facetrack: " + dir + "/summary.json: cannot read (is this a facetrack run folder?)\n");
  ft::write_file(dir, "summary.json", "{\"rho_beta\": [0.4, 1.5, 0.2], \"si_threshold_px\": 30}\n");
  EXPECT_EQ(refused({"report", dir}), "facetrack: " + dir + "/tracking_command.csv: missing\n");
  EXPECT_EQ(refused({"report"}), "facetrack: missing RUN_DIR (see facetrack report --help)\n");
}

TEST(CommandLine, HelpWorksOnEveryCommand) {
  for (const std::vector<std::string>& args : {std::vector<std::string>{"--help"},
                                               {"help"},
                                               {"run", "--help"},
                                               {"launch", "--help"},
                                               {"report", "--help"},
                                               {"config", "--help"},
                                               {"config", "show", "--help"},
                                               {"emulate", "--help"},
                                               {"detect", "--help"}}) {
    const ft::ProcessResult r = ft::run_facetrack(args, 30);
    EXPECT_EQ(r.exit_code, 0) << args[0];
    EXPECT_EQ(r.output.rfind("usage: facetrack", 0), 0u) << r.output;
  }
}

}  // namespace

namespace {

// Input that is not a config at all, or a --set that names nothing: one line, exit 2.
TEST(ConfigRefused, DuplicateKeysNameBothLines) {
  const std::string dir = ft::fresh_dir("dup");
  const std::string text = ft::sim_config_with({{"duration:", "duration: 30.0\nduration: 12"}});
  const std::string file = ft::write_file(dir, "dup.yaml", text);
  const int second = line_of(text, "duration: 12");
  EXPECT_EQ(refused({"run", file}), "facetrack: " + file + ":" + std::to_string(second) +
                                        ": duration: duplicate key (first given at line " + std::to_string(second - 1) +
                                        ")\n");
}

TEST(ConfigRefused, AFolderIsNotAConfig) {
  const std::string dir = ft::fresh_dir("folder");
  EXPECT_EQ(refused({"run", dir}), "facetrack: " + dir + ": is a folder, not a config file\n");
}

TEST(ConfigRefused, ABinaryFileIsRefusedWithoutPrintingItsBytes) {
  const std::string dir = ft::fresh_dir("binary");
  const std::string file = ft::write_file(dir, "model.onnx", std::string("robot: x\n\x08\x01\x12\x00\xff\x1b[2J", 16));
  const std::string out = refused({"run", file});
  EXPECT_EQ(out, "facetrack: " + file + ":2: not a text file (control byte 0x08)\n");
  for (const char c : out) EXPECT_TRUE(c == '\n' || (c >= 0x20 && c < 0x7f)) << static_cast<int>(c);
}

TEST(ConfigRefused, ASetOnAKeyThatDoesNotExistNamesTheSet) {
  const std::string cfg = ft::config_path("sim.yaml");
  EXPECT_EQ(refused({"run", cfg, "--set", "nothing.here=1"}), "facetrack: --set nothing.here: unknown key\n");
  EXPECT_EQ(refused({"run", cfg, "--set", "components.quantizer_robust_law.stepz=1"}),
            "facetrack: --set components.quantizer_robust_law.stepz: unknown key\n");
}

TEST(ConfigRefused, ASetWithAnEmptyValueIsRefused) {
  EXPECT_EQ(refused({"run", ft::config_path("sim.yaml"), "--set", "duration="}),
            "facetrack: --set duration: empty value (give a YAML value, e.g. null for the default)\n");
}

// `facetrack config show` prints every key resolved; reading that output back gives the same
// output, for sim.yaml and every scenario.
class ConfigShow : public ::testing::TestWithParam<std::string> {};

TEST_P(ConfigShow, RoundTrips) {
  const ft::ProcessResult first = ft::run_facetrack({"config", "show", ft::config_path(GetParam())}, 30);
  ASSERT_EQ(first.exit_code, 0) << first.output;
  const std::string file = ft::write_file(ft::fresh_dir("show"), "shown.yaml", first.output);
  const ft::ProcessResult second = ft::run_facetrack({"config", "show", file}, 30);
  ASSERT_EQ(second.exit_code, 0) << second.output;
  auto body = [](const std::string& s) { return s.substr(s.find('\n') + 1); };  // after the heading
  EXPECT_EQ(body(second.output), body(first.output));
  EXPECT_NE(first.output.find("  wheel_base: "), std::string::npos);
  EXPECT_NE(first.output.find("# m/s; > 0;"), std::string::npos) << "units and rules as comments";
}

INSTANTIATE_TEST_SUITE_P(Files, ConfigShow,
                         ::testing::Values("sim.yaml", "scenarios/emulated.yaml", "scenarios/fig4.yaml",
                                           "scenarios/fig5.yaml", "scenarios/fig5_rounding.yaml",
                                           "scenarios/latency.yaml", "scenarios/lost_face.yaml",
                                           "scenarios/render.yaml", "scenarios/singularity.yaml",
                                           "scenarios/walking.yaml"),
                         [](const auto& case_info) {
                           std::string n = case_info.param;
                           for (char& c : n)
                             if (c == '/' || c == '.') c = '_';
                           return n;
                         });

TEST(ConfigShow, AppliesSetsAndRefusesBadConfigLikeRun) {
  const ft::ProcessResult r =
      ft::run_facetrack({"config", "show", ft::config_path("sim.yaml"), "--set", "duration=7.5"}, 30);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("\nduration: 7.5 "), std::string::npos) << r.output;
  EXPECT_EQ(refused({"config", "show", ft::config_path("sim.yaml"), "--set", "camera.fx=-1"}),
            "facetrack: --set camera.fx: must be > 0, got -1\n");
}

// A run folder holding an earlier run is never overwritten without --force; processes of one
// deployment (run --only) share a folder, each writing its own files.
TEST(RunFolder, IsNeverOverwrittenWithoutForce) {
  const std::string dir = ft::fresh_dir("again") + "/run";
  const std::vector<std::string> args{"run",   ft::config_path("sim.yaml"), "--run-dir", dir,
                                      "--set", ft::domain_setting(),        "--set",     "duration=1"};
  ASSERT_EQ(ft::run_facetrack(args, 60).exit_code, 0);
  const std::string before = ft::read_file(dir + "/summary.json");
  EXPECT_EQ(refused(args),
            "facetrack: " + dir +
                ": holds a run already (component_status_base_tilt_driver.csv); give --force to overwrite it\n");
  EXPECT_EQ(ft::read_file(dir + "/summary.json"), before) << "untouched";
  std::vector<std::string> forced = args;
  forced.push_back("--force");
  EXPECT_EQ(ft::run_facetrack(forced, 60).exit_code, 0);
}

// report plots only what it can read: a row cut short, a word, a NaN or a file without one of its
// topic's columns is refused with the file and the line.
TEST(Report, RefusesRowsItCannotParse) {
  const std::string run = ft::run_config("run", ft::config_path("sim.yaml"), "report_rows", {"duration=1"});
  const std::string good = ft::read_file(run + "/robot_state.csv");
  const std::size_t third = good.find('\n', good.find('\n', good.find('\n') + 1) + 1);  // after line 3
  struct Case {
    std::string text;
    std::string expected;
  };
  const std::string csv = run + "/robot_state.csv";
  const std::string header = good.substr(0, good.find('\n') + 1);
  const std::string row2 = good.substr(header.size(), good.find('\n', header.size()) - header.size());
  for (const Case& c :
       {Case{good.substr(0, third + 10), csv + ":4: 1 of 13 columns (a row cut short?)"},
        Case{good.substr(0, third) + "\nabc" + good.substr(third), csv + ":4: stamp_ns: 'abc' is not a finite number"},
        Case{header + "0,nan" + row2.substr(row2.find(',', row2.find(',') + 1)) + "\n",
             csv + ":2: seq: 'nan' is not a finite number"},
        Case{"stamp_ns,seq\n0,1\n", csv + ":1: no column 'z' (a file of another version, or not this topic's?)"}}) {
    std::ofstream(csv) << c.text;
    EXPECT_EQ(refused({"report", run}), "facetrack: " + c.expected + "\n");
  }
}

}  // namespace

// The topic tools (facetrack topics, echo, hz, status) against a deployment, and every refusal
// they make.
#include <gtest/gtest.h>
#include <signal.h>

#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "spawn.h"
#include "test_support.h"

namespace ft = facetrack::test;

namespace {

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// A JSON line of echo as a CSV row: its values, in order, joined by commas (the fields are the
// CSV columns, printed as the recorder prints them).
std::string values_of(const std::string& json) {
  std::string row;
  std::size_t at = 0;
  while ((at = json.find("\":", at)) != std::string::npos) {
    at += 2;
    std::size_t end = at;
    if (json[at] == '"')
      end = json.find('"', at + 1) + 1;
    else
      while (end < json.size() && json[end] != ',' && json[end] != '}') ++end;
    row += (row.empty() ? "" : ",") + json.substr(at, end - at);
    at = end;
  }
  return row;
}

}  // namespace

struct BadToolInput {
  std::string name;
  std::vector<std::string> args;
  std::string error;  // the whole line on stderr
};

class ToolRefuses : public ::testing::TestWithParam<BadToolInput> {};

// Each is refused before the tool joins any domain: one line, exit 2.
TEST_P(ToolRefuses, WithOneLineAndExitTwo) {
  const auto& p = GetParam();
  const ft::ProcessResult r = ft::run_facetrack(p.args, 30);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(r.output, p.error + "\n");
}

static std::string bad_xml() {
  return ft::write_file(ft::fresh_dir("xml"), "broken.xml", "<dds>\n  <profiles>\n  </profile>\n</dds>\n");
}

INSTANTIATE_TEST_SUITE_P(
    Tools, ToolRefuses,
    ::testing::Values(
        BadToolInput{"echo_unknown_topic",
                     {"echo", "wheel_commands"},
                     "facetrack: echo: unknown topic 'wheel_commands' (topics: face_observation, tracking_command, "
                     "wheel_command, robot_state, person_state, component_status, camera_image)"},
        BadToolInput{"hz_unknown_topic",
                     {"hz", "facetrack/r1/nope"},
                     "facetrack: hz: unknown topic 'facetrack/r1/nope' (topics: face_observation, tracking_command, "
                     "wheel_command, robot_state, person_state, component_status, camera_image)"},
        BadToolInput{"echo_topic_of_another_robot",
                     {"echo", "facetrack/r1/wheel_command", "--robot", "r2"},
                     "facetrack: echo: topic facetrack/r1/wheel_command is not robot r2's (--robot)"},
        BadToolInput{"domain_above_232",
                     {"topics", "--domain", "233"},
                     "facetrack: --domain: must be an integer from 0 to 232, got '233'"},
        BadToolInput{"domain_not_a_number",
                     {"status", "--domain", "one"},
                     "facetrack: --domain: must be an integer from 0 to 232, got 'one'"},
        BadToolInput{"profile_missing",
                     {"topics", "--profile", "/nonexistent/profiles.xml"},
                     "facetrack: --profile /nonexistent/profiles.xml: no such file"},
        BadToolInput{"bad_robot_name",
                     {"status", "--robot", "a-b"},
                     "facetrack: --robot: must be 1 to 32 letters, digits or '_', got 'a-b'"},
        BadToolInput{"negative_timeout",
                     {"echo", "robot_state", "--timeout", "-1"},
                     "facetrack: --timeout: must be a number of seconds from 0 to 3600, got '-1'"},
        BadToolInput{"zero_count",
                     {"echo", "robot_state", "--count", "0"},
                     "facetrack: --count: must be a whole number above 0, got '0'"},
        BadToolInput{"echo_without_topic", {"echo"}, "facetrack: missing TOPIC (see facetrack echo --help)"},
        BadToolInput{"replay_rate_zero",
                     {"replay", "run.mcap", "--rate", "0"},
                     "facetrack: --rate: must be a number from 0.001 to 1000, got '0'"},
        BadToolInput{"replay_unknown_topic",
                     {"replay", "run.mcap", "--topics", "face_observation,faces"},
                     "facetrack: --topics: unknown topic 'faces'"},
        BadToolInput{"replay_answers_without_lockstep",
                     {"replay", "run.mcap", "--answers", "tracking_command"},
                     "facetrack: --answers: only with --lockstep"},
        BadToolInput{"replay_answers_not_a_command",
                     {"replay", "run.mcap", "--lockstep", "--answers", "tracking_command,robot_state"},
                     "facetrack: --answers: must be tracking_command, wheel_command or both, got 'robot_state'"},
        BadToolInput{"replay_answers_twice",
                     {"replay", "run.mcap", "--lockstep", "--answers", "wheel_command,wheel_command"},
                     "facetrack: --answers: 'wheel_command' is named twice"},
        BadToolInput{
            "emulate_log_unwritable",
            {"emulate", "create2", "--link", "/tmp/facetrack-tools-test-create2", "--log", "/nonexistent/create2.csv"},
            "facetrack: emulate create2: --log /nonexistent/create2.csv: cannot write"},
        BadToolInput{"emulate_log_of_a_device_that_logs_nothing",
                     {"emulate", "dynamixel", "--link", "/tmp/facetrack-tools-test-dynamixel", "--log", "x.csv"},
                     "facetrack: emulate dynamixel: --log: this device logs nothing (create2 does)"}),
    [](const ::testing::TestParamInfo<BadToolInput>& p) { return p.param.name; });

// The XML parser's own words and line.
TEST(ToolRefuses, AProfileThatIsNotXmlNamingTheFileAndTheLine) {
  const std::string file = bad_xml();
  const ft::ProcessResult r = ft::run_facetrack({"topics", "--profile", file}, 30);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(r.output.rfind("facetrack: --profile " + file + ":2: invalid XML: XML_ERROR_MISMATCHED_ELEMENT (", 0), 0u)
      << r.output;
  EXPECT_NE(r.output.find("profile"), std::string::npos) << r.output;
  EXPECT_EQ(lines_of(r.output).size(), 1u) << r.output;
}

// The same check guards a deployment's dds.profile, at load.
TEST(ToolRefuses, ADeploymentWhoseProfileIsNotXmlAtLoad) {
  const std::string file = bad_xml();
  const ft::ProcessResult r = ft::run_facetrack({"run", ft::config_path("sim.yaml"), "--set", "dds.profile=" + file});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(r.output.rfind("facetrack: --set dds.profile: " + file + ":2: invalid XML: ", 0), 0u) << r.output;
}

// An empty domain: each tool says what it looked for, where and how long, and exits 1.
TEST(ToolsFindNothing, OnAnEmptyDomainWithinTheTimeout) {
  const std::string d = std::to_string(ft::test_domain());
  struct Case {
    std::vector<std::string> args;
    std::string error;
  };
  for (const Case& c : std::vector<Case>{
           {{"echo", "wheel_command"},
            "facetrack: echo: no writer of facetrack/*/wheel_command on domain " + d + " within 0.5 s"},
           {{"hz", "face_observation", "--robot", "r7"},
            "facetrack: hz: no writer of facetrack/r7/face_observation on domain " + d + " within 0.5 s"},
           {{"status"},
            "facetrack: status: no component publishes facetrack/*/component_status on domain " + d + " within 0.5 s"},
           {{"topics"}, "facetrack: topics: no topics on domain " + d + " within 0.5 s"},
       }) {
    std::vector<std::string> args = c.args;
    for (const char* a : {"--domain", d.c_str(), "--timeout", "0.5"}) args.emplace_back(a);
    const ft::ProcessResult r = ft::run_facetrack(args, 30);
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_EQ(r.output, c.error + "\n");
  }
}

// Against a launched real-time run, one process per component: topics names every writer and
// reader, status shows every component RUNNING, echo prints samples that are rows of the run's
// own log, and hz measures the camera's 30 fps.
TEST(Tools, WatchALaunchedRealTimeRun) {
  const std::string d = std::to_string(ft::test_domain());
  const std::string run = ft::fresh_dir("run");
  ft::Spawned launch({"launch", ft::config_path("sim.yaml"), "--run-dir", run, "--force", "--set", "domain=" + d,
                      "--set", "clock=realtime", "--set", "duration=25", "--set", "launch.status_period=1"});
  // Every process is up (the supervisor's first status line names the last of them).
  ASSERT_TRUE(launch.read_until("launch: status: tracking_controller up")) << launch.output();
  const std::vector<std::string> on{"--domain", d, "--timeout", "10"};
  auto tool = [&](std::vector<std::string> args) {
    args.insert(args.end(), on.begin(), on.end());
    return ft::run_facetrack(args, 60);
  };

  const ft::ProcessResult status = tool({"status", "--robot", "sim_robot"});
  ASSERT_EQ(status.exit_code, 0) << status.output;
  const auto rows = lines_of(status.output);
  ASSERT_EQ(rows.size(), 5u) << status.output;
  EXPECT_EQ(rows[0].rfind("ROBOT ", 0), 0u) << status.output;
  for (const char* c : {"base_tilt_driver", "camera_face_detector", "quantizer_robust_law", "tracking_controller"}) {
    bool found = false;
    for (const auto& row : rows)
      found = found || (row.find(std::string(" ") + c + " ") != std::string::npos &&
                        (row.find(" RUNNING ") != std::string::npos || row.find(" STARTING ") != std::string::npos));
    EXPECT_TRUE(found) << c << "\n" << status.output;
  }

  const ft::ProcessResult topics = tool({"topics", "--robot", "sim_robot", "--timeout", "2"});
  ASSERT_EQ(topics.exit_code, 0) << topics.output;
  for (const auto& [topic, writer, reader] : std::vector<std::tuple<std::string, std::string, std::string>>{
           {"face_observation", "camera_face_detector", "tracking_controller"},
           {"tracking_command", "tracking_controller", "quantizer_robust_law"},
           {"wheel_command", "quantizer_robust_law", "base_tilt_driver"},
           {"robot_state", "base_tilt_driver", "tracking_controller"}}) {
    const std::string head = "facetrack/sim_robot/" + topic + "  facetrack::msg::";
    const auto at = topics.output.find(head);
    ASSERT_NE(at, std::string::npos) << topic << "\n" << topics.output;
    const std::string block = topics.output.substr(at, topics.output.find("\nfacetrack/", at + 1) - at);
    EXPECT_NE(block.find("  writer  facetrack.sim_robot." + writer + " on "), std::string::npos) << block;
    EXPECT_NE(block.find("  reader  facetrack.sim_robot." + reader + " on "), std::string::npos) << block;
    // The writer's tap for a live viewer (runtime/view_tap.h) is no second writer of the topic.
    EXPECT_EQ(block.find("  writer  ", block.find("  writer  ") + 1), std::string::npos) << block;
  }

  const ft::ProcessResult json = tool({"echo", "wheel_command", "--json", "--count", "5"});
  ASSERT_EQ(json.exit_code, 0) << json.output;
  const auto samples = lines_of(json.output);
  ASSERT_EQ(samples.size(), 5u) << json.output;
  for (const auto& s : samples) EXPECT_EQ(s.rfind("{\"stamp_ns\":", 0), 0u) << s;

  const ft::ProcessResult yaml = tool({"echo", "facetrack/sim_robot/robot_state", "--count", "2"});
  ASSERT_EQ(yaml.exit_code, 0) << yaml.output;
  EXPECT_EQ(yaml.output.rfind("---\nstamp_ns: ", 0), 0u) << yaml.output;
  EXPECT_NE(yaml.output.find("\nlast_command_seq: "), std::string::npos) << yaml.output;

  const ft::ProcessResult hz = tool({"hz", "face_observation", "--duration", "3"});
  ASSERT_EQ(hz.exit_code, 0) << hz.output;
  const auto hz_lines = lines_of(hz.output);
  ASSERT_FALSE(hz_lines.empty());
  double rate = 0;
  const std::string& last = hz_lines.back();
  ASSERT_EQ(std::sscanf(last.c_str() + last.find(" samples, ") + 10, "%lf Hz", &rate), 1) << hz.output;
  EXPECT_GT(rate, 20.0) << hz.output;  // the camera's 30 fps, loosely: the machine is shared
  EXPECT_LT(rate, 40.0) << hz.output;

  ::kill(launch.pid(), SIGINT);
  EXPECT_EQ(launch.finish(), 0) << launch.output();
  // What echo printed was published: each JSON sample is a row of the run's own log.
  std::set<std::string> logged;
  std::ifstream csv(run + "/wheel_command.csv");
  for (std::string line; std::getline(csv, line);) logged.insert(line);
  for (const auto& s : samples) EXPECT_EQ(logged.count(values_of(s)), 1u) << values_of(s);

  // The driver logged when each WheelCommand arrived: after it was captured, and only those
  // the quantizer sent.
  const ft::Csv sent = ft::read_csv(run + "/wheel_command.csv");
  const ft::Csv received = ft::read_csv(run + "/received_wheel_command_by_base_tilt_driver.csv");
  ASSERT_GT(received.rows, 100u);
  const std::set<double> seqs(sent["seq"].begin(), sent["seq"].end());
  for (std::size_t i = 0; i < received.rows; ++i) {
    EXPECT_EQ(seqs.count(received["seq"][i]), 1u) << received["seq"][i];
    EXPECT_GE(received["received_ns"][i], received["stamp_ns"][i]);
  }
}

// facetrack info checks a recording whole and prints what it holds: the messages per channel, the
// duration, whether it is indexed, the data section's CRC. A damaged file is one line and exit 2.
TEST(Info, PrintsARecordingsChannelsAndCountsAndRefusesADamagedOne) {
  const std::string corpus = ft::source_dir() + "/tests/fuzz/corpus/fuzz_mcap/";
  const ft::ProcessResult r = ft::run_facetrack({"info", corpus + "nine_frames_with_crc.mcap"}, 30);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("\nmessages:    40\n"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\nlibrary:     facetrack"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\ncompression: none (no chunks: not indexed)\n"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\nindexed:     no (a reader must stream it whole)\n"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\ndata crc:    present, matches\n"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\nchannels:    6\n"), std::string::npos) << r.output;
  const std::pair<const char*, int> counts[] = {{"robot_state", 10},
                                                {"tracking_command", 9},
                                                {"wheel_command", 9},
                                                {"component_status", 12},
                                                {"face_observation", 0}};
  for (const auto& [topic, n] : counts)
    EXPECT_TRUE(std::regex_search(
        r.output, std::regex(std::string("facetrack/sim_robot/") + topic + " +" + std::to_string(n) + " msgs")))
        << topic << "\n"
        << r.output;
  // What record writes now: zstd chunks, indexed.
  const ft::ProcessResult indexed = ft::run_facetrack({"info", corpus + "nine_frames_indexed_zstd.mcap"}, 30);
  ASSERT_EQ(indexed.exit_code, 0) << indexed.output;
  EXPECT_NE(indexed.output.find("\nindexed:     yes (statistics, a chunk index per chunk, message indexes)\n"),
            std::string::npos)
      << indexed.output;
  EXPECT_TRUE(std::regex_search(indexed.output, std::regex("\ncompression: zstd \\[[0-9]+/[0-9]+ chunks\\]")))
      << indexed.output;
  const ft::ProcessResult plain = ft::run_facetrack({"info", corpus + "nine_frames.mcap"}, 30);
  ASSERT_EQ(plain.exit_code, 0) << plain.output;
  EXPECT_NE(plain.output.find("\ndata crc:    none\n"), std::string::npos) << plain.output;

  const ft::ProcessResult bad = ft::run_facetrack({"info", corpus + "crc-one_flipped_bit.mcap"}, 30);
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("the data section's CRC does not match"), std::string::npos) << bad.output;
  EXPECT_EQ(bad.output.find('\n'), bad.output.size() - 1) << "one line: " << bad.output;
  const ft::ProcessResult none = ft::run_facetrack({"info", corpus}, 30);
  EXPECT_EQ(none.exit_code, 2) << none.output;
  EXPECT_EQ(none.output, "facetrack: " + corpus + ": is a folder, not an MCAP file\n");
}

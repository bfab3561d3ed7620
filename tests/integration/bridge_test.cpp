// facetrack bridge, read by Foxglove's own client library (tests/outside/foxglove_ws, installed
// from its lockfile): every topic of a launched real-time robot arrives and decodes from the
// advertised schema as the run folder logged it, a secure deployment's too; a client can publish
// nothing, and garbage, big frames and floods disconnect it while the robot keeps its rate; the
// live page in Debian's Chromium follows the run, and shows a killed component as not running
// until the supervisor has restarted it; and the bridge listens on loopback unless told otherwise.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "spawn.h"
#include "test_support.h"

namespace ft = facetrack::test;
using Clock = std::chrono::steady_clock;

namespace {

const std::vector<std::string> kTopics{"face_observation", "tracking_command", "wheel_command", "robot_state",
                                       "person_state",     "component_status", "camera_image"};

// The URL in the bridge's first line ("bridge: ws://127.0.0.1:PORT serves ..."), "" if none yet.
std::string url_in(const std::string& output) {
  std::smatch m;
  return std::regex_search(output, m, std::regex("bridge: (ws://[0-9.]+:[0-9]+)")) ? m[1].str() + "/" : "";
}

std::string node_client(const std::string& client_dir) { return "node " + client_dir + "/client.mjs "; }

struct Decoded {
  std::map<std::string, std::vector<std::string>> rows;  // topic suffix -> JSON rows
  std::string err;
};

// `node client.mjs URL SECONDS read`: what it decoded, by topic suffix.
Decoded read_with_foxglove(const std::string& client_dir, const std::string& url, int seconds,
                           const std::string& out_dir) {
  const std::string out = out_dir + "/decoded.txt", err = out_dir + "/client.err";
  const int rc = std::system(
      (node_client(client_dir) + url + " " + std::to_string(seconds) + " read >" + out + " 2>" + err).c_str());
  EXPECT_EQ(rc, 0) << ft::read_file(err);
  Decoded d;
  d.err = ft::read_file(err);
  std::istringstream in(ft::read_file(out));
  for (std::string line; std::getline(in, line);) {
    const auto tab = line.find('\t');
    if (tab == std::string::npos) continue;
    d.rows[line.substr(line.rfind('/', tab) + 1, tab - line.rfind('/', tab) - 1)].push_back(line.substr(tab + 1));
  }
  return d;
}

// Every topic arrives, and wheel_command's and face_observation's values are the run folder's
// rows of the same seq (the second column of both).
void expect_decoded_as_logged(const Decoded& d, const std::string& run) {
  EXPECT_NE(d.err.find("capabilities: []"), std::string::npos) << "read-only: no clientPublish\n" << d.err;
  for (const auto& topic : kTopics) EXPECT_FALSE(d.rows.count(topic) == 0 || d.rows.at(topic).empty()) << topic;
  for (const char* topic : {"face_observation", "wheel_command"}) {
    SCOPED_TRACE(topic);
    std::map<std::string, std::string> logged;  // seq -> canonical row
    for (const auto& row : ft::csv_lines(run + "/" + topic + ".csv")) {
      const std::string c = ft::canonical_csv_row(row);
      const auto a = c.find('|');
      logged[c.substr(a + 1, c.find('|', a + 1) - a - 1)] = c;
    }
    ASSERT_TRUE(d.rows.count(topic));
    std::size_t matched = 0;
    for (const auto& json : d.rows.at(topic)) {
      const std::string c = ft::canonical_json_row(json);
      const auto a = c.find('|');
      const std::string seq = c.substr(a + 1, c.find('|', a + 1) - a - 1);
      ASSERT_TRUE(logged.count(seq)) << "seq " << seq << " was never logged";
      EXPECT_EQ(c, logged[seq]);
      ++matched;
    }
    // bridge.rate, 10 Hz, for 4 s, from idle-priority taps: another test on the same 2 cores took
    // it to 22 once, so the floor is half the rate.
    EXPECT_GE(matched, 20u) << "bridge.rate, 10 Hz, for 4 s";
  }
}

void launch_and_read(const std::string& name, const std::string& config, int domain, bool secure) {
  const std::string dir = ft::fresh_dir(name);
  const std::string client = ft::node_package("foxglove_ws", dir + "/client");
  ASSERT_FALSE(client.empty()) << ft::read_file(dir + "/client/npm.log");
  const std::string run = dir + "/run";
  ft::Spawned launcher({"launch", config, "--run-dir", run, "--force", "--set", "domain=" + std::to_string(domain),
                        "--set", "clock=realtime", "--set", "duration=12", "--set", "bridge.enabled=true", "--set",
                        "bridge.port=0"});
  ASSERT_TRUE(launcher.read_until("bridge: ws://")) << launcher.output();
  const std::string url = url_in(launcher.output());
  ASSERT_FALSE(url.empty()) << launcher.output();
  ASSERT_TRUE(launcher.read_until("mode=TRACKING")) << launcher.output();
  const Decoded d = read_with_foxglove(client, url, 5, dir);
  ASSERT_EQ(launcher.finish(), 0) << launcher.output();
  if (secure) {
    EXPECT_NE(launcher.output().find("robot sim_robot on domain " + std::to_string(domain) + ", secure as bridge"),
              std::string::npos)
        << launcher.output();
  }
  expect_decoded_as_logged(d, run);
}

// A real-time robot in its own processes (launch), the bridge one of them: Foxglove's client gets
// every topic, and decodes each from the schema it was advertised.
TEST(Bridge, FoxglovesClientDecodesEveryTopicOfALaunchedRobotAsItsRunFolderLoggedIt) {
  launch_and_read("bridge_launch", ft::config_path("sim.yaml"), ft::test_domain(), false);
}

// The same with DDS Security on: the bridge joins with its own read-only identity ("bridge").
TEST(Bridge, ASecureDeploymentIsServedUnderTheBridgesOwnReadOnlyIdentity) {
  const int domain = ft::test_domain();
  const std::string ks = ft::make_keystore("bridge_keystore", domain);
  const std::string config = ft::secure_config(ft::fresh_dir("bridge_secure_config"), domain, ks, "on");
  launch_and_read("bridge_secure", config, domain, true);
}

// Frames per second of face_observation.csv between two system-clock times, and its longest gap.
std::pair<double, double> rate_between(const std::string& run, std::int64_t from_ns, std::int64_t to_ns) {
  const ft::Csv obs = ft::read_csv(run + "/face_observation.csv");
  std::size_t n = 0;
  double last = 0, gap = 0;
  for (std::size_t i = 0; i < obs.rows; ++i) {
    const double t = obs["stamp_ns"][i];
    if (t < static_cast<double>(from_ns) || t > static_cast<double>(to_ns)) continue;
    if (n > 0) gap = std::max(gap, (t - last) * 1e-9);
    last = t;
    ++n;
  }
  return {static_cast<double>(n) / (static_cast<double>(to_ns - from_ns) * 1e-9), gap};
}

std::int64_t system_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// A client may publish nothing; what is not the protocol, a frame above bridge.max_message and
// 10,000 subscribe requests each disconnect it; and the robot keeps its 30 Hz meanwhile, while the
// bridge goes on serving the next client.
TEST(Bridge, RefusesPublishingAndDisconnectsGarbageBigFramesAndFloodsWhileTheRobotKeepsItsRate) {
  const std::string dir = ft::fresh_dir("bridge_abuse");
  const std::string client = ft::node_package("foxglove_ws", dir + "/client");
  ASSERT_FALSE(client.empty()) << ft::read_file(dir + "/client/npm.log");
  const std::string run = dir + "/run", domain = ft::domain_setting();
  ft::Spawned robot({"run", ft::config_path("sim.yaml"), "--run-dir", run, "--force", "--set", domain, "--set",
                     "clock=realtime", "--set", "duration=16"});
  ft::Spawned bridge(
      {"bridge", ft::config_path("sim.yaml"), "--set", domain, "--set", "bridge.port=0", "--duration", "15"});
  ASSERT_TRUE(bridge.read_until("bridge: ws://")) << bridge.output();
  const std::string url = url_in(bridge.output());
  // The robot is up once observations come through the bridge; its start-up is not measured.
  const Decoded before = read_with_foxglove(client, url, 2, dir);
  ASSERT_TRUE(before.rows.count("face_observation")) << before.err;
  const std::int64_t from = system_ns();
  std::map<std::string, std::string> said;
  for (const char* mode : {"publish", "garbage", "big", "flood"}) {
    const std::string err = dir + "/" + mode + ".err";
    EXPECT_EQ(std::system((node_client(client) + url + " 3 " + mode + " >/dev/null 2>" + err).c_str()), 0);
    said[mode] = ft::read_file(err);
  }
  const std::int64_t to = system_ns();
  EXPECT_NE(said["publish"].find("status 2: advertise refused: this bridge is read-only"), std::string::npos)
      << said["publish"];
  EXPECT_NE(said["publish"].find("status 2: message data refused: this bridge is read-only"), std::string::npos)
      << said["publish"];
  EXPECT_NE(said["garbage"].find("closed 1008 a text frame that is not JSON"), std::string::npos) << said["garbage"];
  EXPECT_NE(said["big"].find("closed "), std::string::npos) << said["big"];
  EXPECT_EQ(said["big"].find("still open"), std::string::npos) << said["big"];
  // Closed by the bridge: what the client last reads may be its close frame (1008) or, with 10,000
  // requests still unread at the bridge, a reset (1006); the bridge says why either way.
  EXPECT_TRUE(said["flood"].find("closed 1008 ") != std::string::npos ||
              said["flood"].find("closed 1006 ") != std::string::npos)
      << said["flood"];
  const Decoded after = read_with_foxglove(client, url, 2, dir);
  EXPECT_GE(after.rows.count("face_observation") ? after.rows.at("face_observation").size() : 0u, 15u)
      << "the next client is served (bridge.rate, 10 Hz, for 2 s)";
  EXPECT_EQ(bridge.finish(), 0) << bridge.output();
  EXPECT_EQ(robot.finish(), 0) << robot.output();
  EXPECT_NE(bridge.output().find("disconnected: a text frame that is not JSON"), std::string::npos) << bridge.output();
  EXPECT_NE(bridge.output().find("disconnected: more than 64 subscriptions"), std::string::npos) << bridge.output();
  EXPECT_NE(bridge.output().find("closed: Message too big (1009)"), std::string::npos) << bridge.output();
  const auto [rate, gap] = rate_between(run, from, to);
  EXPECT_GE(rate, 27.0) << "FaceObservation frames per second during the abuse";
  EXPECT_LT(gap, 0.2) << "s, the longest gap between two observations";
}

// The live page in Debian's Chromium (puppeteer-core drives it) on a launched real-time robot:
// its numbers are the run folder's for the seq it shows, its image changes, and a component
// killed with SIGKILL shows as not running within 2 s, then running again after the restart.
TEST(Bridge, TheLivePageFollowsTheRunAndShowsAKilledComponentUntilItIsRestarted) {
  const std::string dir = ft::fresh_dir("bridge_page");
  const std::string client = ft::node_package("foxglove_ws", dir + "/client");
  ASSERT_FALSE(client.empty()) << ft::read_file(dir + "/client/npm.log");
  const std::string run = dir + "/run";
  ft::Spawned launcher({"launch", ft::config_path("sim.yaml"), "--run-dir", run, "--force", "--set",
                        ft::domain_setting(), "--set", "clock=realtime", "--set", "duration=24", "--set",
                        "bridge.enabled=true", "--set", "bridge.port=0"});
  ASSERT_TRUE(launcher.read_until("bridge: ws://")) << launcher.output();
  std::string url = url_in(launcher.output());
  url = "http://" + url.substr(5);
  ASSERT_TRUE(launcher.read_until("mode=TRACKING")) << launcher.output();
  // The quantizer: its rows are not the ones compared (a SIGKILLed process loses the rows it had
  // not yet written out).
  const auto victims = ft::find_processes({"--only", "quantizer_robust_law", "--run-dir", run});
  ASSERT_EQ(victims.size(), 1u);
  const std::string shot = dir + "/live_page.png", out = dir + "/page.txt", err = dir + "/page.err";
  const int rc = std::system(("node " + client + "/page.mjs " + url + " " + shot + " " + std::to_string(victims[0]) +
                              " quantizer_robust_law >" + out + " 2>" + err)
                                 .c_str());
  ASSERT_EQ(rc, 0) << ft::read_file(err) << ft::read_file(out);
  EXPECT_EQ(launcher.finish(), 0) << launcher.output();
  const std::string page = ft::read_file(out);
  std::cout << page;

  // "shown SEQ x_e y_e d_e v w w_t MS": as the run folder logged that seq, to the digits shown.
  std::map<std::string, std::vector<double>> logged;
  const ft::Csv cmd = ft::read_csv(run + "/tracking_command.csv");
  for (std::size_t i = 0; i < cmd.rows; ++i)
    logged[std::to_string(static_cast<long long>(cmd["seq"][i]))] = {
        cmd["x_e"][i], cmd["y_e"][i], cmd["d_e"][i], cmd["v"][i], cmd["w"][i], cmd["w_t"][i], cmd["stamp_ns"][i]};
  std::istringstream in(page);
  int shown = 0;
  std::set<std::string> seqs;
  for (std::string line; std::getline(in, line);) {
    std::istringstream w(line);
    std::string word, seq;
    w >> word;
    if (word != "shown") continue;
    w >> seq;
    ASSERT_TRUE(logged.count(seq)) << line;
    const double tolerance[] = {0.0005, 0.0005, 0.0005, 0.00005, 0.00005, 0.00005};  // half the last digit shown
    for (std::size_t k = 0; k < 6; ++k) {
      double v = 0;
      w >> v;
      EXPECT_NEAR(v, logged[seq][k], tolerance[k]) << line;
    }
    // Within one update (0.1 s) of its capture, and the frame period and latency beside.
    double read_ms = 0;
    w >> read_ms;
    EXPECT_LT(read_ms * 1e-3 - logged[seq][6] * 1e-9, 0.25) << "s from capture to shown: " << line;
    seqs.insert(seq);
    ++shown;
  }
  EXPECT_GE(shown, 10);
  EXPECT_GE(seqs.size(), 8u) << "the numbers move with the run";
  std::smatch m;
  ASSERT_TRUE(std::regex_search(page, m, std::regex("images (\\d+) distinct (\\d+)"))) << page;
  EXPECT_GE(std::stoi(m[2]), 5) << "the image changes";
  ASSERT_TRUE(std::regex_search(page, m, std::regex("not running after ([0-9.]+) s"))) << page;
  EXPECT_LT(std::stod(m[1]), 2.0);
  EXPECT_TRUE(std::regex_search(page, m, std::regex("running again after ([0-9.]+) s"))) << page;
  EXPECT_TRUE(std::ifstream(shot).good()) << "the screenshot, a test artefact: " << shot;
}

// Any address but loopback takes bridge.expose; a port out of range is refused at load, a port
// that is taken when binding: one line each, exit 2, and the bridge never serves.
TEST(Bridge, ListensOnLoopbackUnlessExposedAndRefusesABadOrTakenPortWithOneLine) {
  const std::string sim = ft::config_path("sim.yaml");
  const ft::ProcessResult open = ft::run_facetrack({"bridge", sim, "--set", "bridge.address=0.0.0.0"});
  EXPECT_EQ(open.exit_code, 2);
  EXPECT_EQ(
      open.output,
      "facetrack: --set bridge.address: '0.0.0.0' is not loopback: set bridge.expose: true to serve other hosts\n");
  const ft::ProcessResult range = ft::run_facetrack({"bridge", sim, "--set", "bridge.port=70000"});
  EXPECT_EQ(range.exit_code, 2);
  EXPECT_NE(range.output.find("bridge.port: must be in [0, 65535], got 70000"), std::string::npos) << range.output;
  EXPECT_EQ(std::count(range.output.begin(), range.output.end(), '\n'), 1) << range.output;

  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  ASSERT_EQ(::listen(fd, 1), 0);
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  const std::string port = std::to_string(ntohs(a.sin_port));
  const ft::ProcessResult taken =
      ft::run_facetrack({"bridge", sim, "--set", ft::domain_setting(), "--set", "bridge.port=" + port});
  EXPECT_EQ(taken.exit_code, 2);
  EXPECT_EQ(taken.output,
            "facetrack: " + sim + ": bridge.port: cannot listen on 127.0.0.1:" + port + ": Address already in use\n");
  // Under launch the robot runs without its viewer: the bridge is not restarted, and the run ends
  // as it would have.
  const ft::ProcessResult launched = ft::run_facetrack(
      {"launch", sim, "--run-dir", ft::fresh_dir("bridge_taken") + "/run", "--force", "--set", ft::domain_setting(),
       "--set", "duration=2", "--set", "bridge.enabled=true", "--set", "bridge.port=" + port});
  ::close(fd);
  EXPECT_EQ(launched.exit_code, 0) << launched.output;
  EXPECT_NE(launched.output.find("bridge exited with code 2 (its config or port: its line above); not restarted, the "
                                 "robot goes on"),
            std::string::npos)
      << launched.output;
}

}  // namespace

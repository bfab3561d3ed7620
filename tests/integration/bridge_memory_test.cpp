// A client that subscribes to every channel of a real-time robot and then never reads, for 60 s:
// the bridge's resident memory stays bounded (each subscription keeps its newest bridge.queue
// messages behind bridge.client_buffer of socket), the rest is dropped and counted, and the robot
// keeps its rate.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <iostream>
#include <regex>
#include <string>
#include <thread>

#include "spawn.h"
#include "test_support.h"

namespace ft = facetrack::test;

namespace {

long rss_kb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}

TEST(BridgeMemory, AClientThatNeverReadsFor60SecondsKeepsTheBridgesMemoryBounded) {
  const std::string dir = ft::fresh_dir("bridge_memory");
  const std::string client = ft::node_package("foxglove_ws", dir + "/client");
  ASSERT_FALSE(client.empty()) << ft::read_file(dir + "/client/npm.log");
  const std::string run = dir + "/run", domain = ft::domain_setting();
  // Images at the camera's 30 Hz and best quality: about 1 MB/s, which fills the sockets' kernel
  // buffers within seconds, so the bridge's own queues are what is measured.
  const std::vector<std::string> more{"--set", "components.camera_face_detector.image_rate=30", "--set",
                                      "components.camera_face_detector.image_quality=100"};
  std::vector<std::string> args{"run",
                                ft::config_path("sim.yaml"),
                                "--run-dir",
                                run,
                                "--force",
                                "--set",
                                domain,
                                "--set",
                                "clock=realtime",
                                "--set",
                                "duration=75"};
  args.insert(args.end(), more.begin(), more.end());
  ft::Spawned robot(args);
  std::vector<std::string> bargs{
      "bridge", ft::config_path("sim.yaml"), "--set", domain, "--set", "bridge.port=0", "--duration", "72"};
  bargs.insert(bargs.end(), more.begin(), more.end());
  ft::Spawned bridge(bargs);
  ASSERT_TRUE(bridge.read_until("bridge: ws://")) << bridge.output();
  std::smatch m;
  const std::string out = bridge.output();
  ASSERT_TRUE(std::regex_search(out, m, std::regex("(ws://[0-9.]+:[0-9]+)")));
  ft::Spawned stalled("/usr/bin/env", {"node", client + "/client.mjs", m[1].str() + "/", "66", "stall"});
  ASSERT_TRUE(bridge.read_until("connected (1 now)")) << bridge.output();
  // Sampled once a second (a measurement, not a wait for anything): its queues and socket
  // buffers fill within a few seconds, and from then on it must not grow.
  long settled = 0, peak = 0;
  for (int s = 1; s <= 60; ++s) {
    std::this_thread::sleep_for(std::chrono::seconds(1));
    const long kb = rss_kb(bridge.pid());
    ASSERT_GT(kb, 0);
    if (s == 10) settled = kb;
    if (s >= 10) peak = std::max(peak, kb);
  }
  std::cout << "bridge RSS: " << settled << " kB at 10 s, at most " << peak << " kB up to 60 s\n";
  EXPECT_LT(peak - settled, 8 * 1024) << "kB grown between 10 s and 60 s";
  EXPECT_LT(peak, 200 * 1024) << "kB";
  EXPECT_EQ(stalled.finish(), 0) << stalled.output();
  EXPECT_EQ(bridge.finish(), 0) << bridge.output();
  ASSERT_TRUE(std::regex_search(bridge.output(), m, std::regex("(\\d+) dropped for slow clients"))) << bridge.output();
  EXPECT_GT(std::stoll(m[1]), 1000) << "a minute of 30 Hz topics, never read";
  EXPECT_EQ(robot.finish(), 0) << robot.output();
  const ft::Csv obs = ft::read_csv(run + "/face_observation.csv");
  EXPECT_GT(obs.rows, 30u * 70u) << "FaceObservation kept its 30 Hz";
}

}  // namespace

// facetrack record and replay: a launched lockstep run recorded into MCAP, read back by the
// libraries Foxglove uses as facetrack logged it, and replayed into a fresh controller and
// quantizer that then command exactly what was recorded. Damaged files are refused whole.
#include <gtest/gtest.h>
#include <signal.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "facetrack/app/mcap.h"
#include "spawn.h"
#include "test_support.h"

namespace ft = facetrack::test;
namespace mcap = facetrack::app::mcap;

namespace {

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Where two logs part: the line number, and that line of each (a whole log is too long to print).
std::string first_difference(const std::string& got, const std::string& want) {
  std::istringstream a(got), b(want);
  std::string la, lb;
  for (int line = 1;; ++line) {
    const bool more_a = static_cast<bool>(std::getline(a, la)), more_b = static_cast<bool>(std::getline(b, lb));
    if (!more_a && !more_b) return "equal";
    if (!more_a || !more_b || la != lb)
      return "line " + std::to_string(line) + ": got '" + (more_a ? la : "<end>") + "', recorded '" +
             (more_b ? lb : "<end>") + "'";
  }
}

// "topic: n, ..." of a recording, to tell which topic came short.
std::string messages_per_topic(const std::string& file) {
  try {
    const mcap::Contents c = mcap::read(file);
    std::map<std::string, int> n;
    for (const auto& ch : c.channels) n[ch.topic] = 0;
    for (const auto& m : c.messages) ++n[c.channel(m.channel_id)->topic];
    std::string out;
    for (const auto& [topic, count] : n) out += topic + ": " + std::to_string(count) + "; ";
    return out;
  } catch (const mcap::Error& e) {
    return e.what();
  }
}

// Records a launched lockstep run of `duration` s on this test's domain; the run folder.
std::string record_a_run(const std::string& file, const std::string& duration) {
  ft::Spawned recorder({"record", ft::config_path("sim.yaml"), "-o", file, "--set", ft::domain_setting()});
  EXPECT_TRUE(recorder.read_until("recording 7 topics")) << recorder.output();
  const std::string run = ft::run_config("launch", ft::config_path("sim.yaml"), "run", {"duration=" + duration});
  ::kill(recorder.pid(), SIGINT);
  EXPECT_EQ(recorder.finish(), 0) << recorder.output();
  EXPECT_NE(recorder.output().find(" messages on 7 topics in " + file), std::string::npos)
      << recorder.output() << "per topic: " << messages_per_topic(file);
  return run;
}

}  // namespace

// A recorder started before a composed lockstep run (one process, the run over in about a second)
// gets every sample of every topic, as it does of a launched one: its readers ask what the
// lockstep writers offer (transient-local, reliable), and the run's end waits for them to match.
TEST(Record, GetsEveryTopicOfAComposedLockstepRunStartedAfterIt) {
  const std::string file = ft::fresh_dir("record_composed") + "/run.mcap";
  ft::Spawned recorder({"record", ft::config_path("sim.yaml"), "-o", file, "--set", ft::domain_setting()});
  ASSERT_TRUE(recorder.read_until("recording 7 topics")) << recorder.output();
  ft::run_config("run", ft::config_path("sim.yaml"), "composed_run", {"duration=3"});
  ::kill(recorder.pid(), SIGINT);
  ASSERT_EQ(recorder.finish(), 0) << recorder.output();
  const std::string counts = messages_per_topic(file);
  for (const char* topic : {"face_observation", "person_state", "tracking_command", "wheel_command"})
    EXPECT_NE(counts.find(std::string("facetrack/sim_robot/") + topic + ": 90;"), std::string::npos)
        << topic << ": " << counts;
  EXPECT_NE(counts.find("facetrack/sim_robot/robot_state: 91;"), std::string::npos) << counts;
}

// Foxglove's libraries (@mcap/core, @foxglove/omgidl-parser and -serialization, installed from
// tests/outside/mcap_reader's lockfile) decode every message of every topic from the file's own
// schema, and each is a row of the run's CSV log.
TEST(Record, AFileFoxglovesLibrariesDecodeAsTheRunLoggedIt) {
  const std::string dir = ft::fresh_dir("record");
  const std::string file = dir + "/run.mcap";
  const std::string run = record_a_run(file, "5");

  const std::string reader = ft::node_package("mcap_reader", dir + "/reader");
  ASSERT_FALSE(reader.empty()) << ft::read_file(dir + "/reader/npm.log");
  const std::string decoded = dir + "/decoded.txt";
  ASSERT_EQ(std::system(("node " + reader + "/read.mjs " + file + " >" + decoded + " 2>" + dir + "/node.err").c_str()),
            0)
      << ft::read_file(dir + "/node.err");
  // Opened as Foxglove opens a file to seek in it, by its index: the same messages.
  const std::string seeked = dir + "/indexed.txt";
  ASSERT_EQ(
      std::system(
          ("node " + reader + "/read.mjs " + file + " --indexed >" + seeked + " 2>" + dir + "/index.err").c_str()),
      0)
      << ft::read_file(dir + "/index.err");
  const auto sorted_lines = [](const std::string& text) {
    std::multiset<std::string> lines;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) lines.insert(line);
    return lines;
  };
  EXPECT_EQ(sorted_lines(ft::read_file(seeked)), sorted_lines(ft::read_file(decoded)));

  std::map<std::string, std::vector<std::string>> got;  // topic suffix -> canonical rows
  std::istringstream in(ft::read_file(decoded));
  for (std::string line; std::getline(in, line);) {
    const auto tab = line.find('\t');
    ASSERT_NE(tab, std::string::npos) << line;
    got[line.substr(line.rfind('/', tab) + 1, tab - line.rfind('/', tab) - 1)].push_back(
        ft::canonical_json_row(line.substr(tab + 1)));
  }
  for (const char* topic : {"face_observation", "tracking_command", "wheel_command", "robot_state", "person_state"}) {
    SCOPED_TRACE(topic);
    std::multiset<std::string> logged, decoded_rows(got[topic].begin(), got[topic].end());
    for (const auto& row : ft::csv_lines(run + "/" + topic + ".csv")) logged.insert(ft::canonical_csv_row(row));
    ASSERT_GE(logged.size(), 150u);
    // Every logged row, and nothing else (lockstep re-sends a sample it is asked for again,
    // unlogged: the same row twice). A lockstep writer keeps the run's every sample for a reader
    // that matches late, so the recorder gets the run from its first frame, however late it is
    // discovered.
    const std::set<std::string> distinct(decoded_rows.begin(), decoded_rows.end());
    const std::set<std::string> all(logged.begin(), logged.end());
    for (const auto& row : distinct) EXPECT_EQ(all.count(row), 1u) << row;
    EXPECT_EQ(distinct.size(), all.size());
  }
  // camera_image, Foxglove's own type: every image the camera logged, decoded from the schema.
  const std::size_t images = ft::csv_lines(run + "/camera_image.csv").size();
  EXPECT_GE(images, 40u) << "10 Hz for 5 s";
  EXPECT_EQ(std::set<std::string>(got["camera_image"].begin(), got["camera_image"].end()).size(), images);
  std::set<std::string> statuses;
  for (const char* c : {"camera_face_detector", "tracking_controller", "quantizer_robust_law", "base_tilt_driver"})
    for (const auto& row : ft::csv_lines(run + "/component_status_" + c + ".csv"))
      statuses.insert(ft::canonical_csv_row(row));
  ASSERT_FALSE(got["component_status"].empty());
  for (const auto& row : got["component_status"]) EXPECT_EQ(statuses.count(row), 1u) << row;
}

// The camera's observations and the driver's states, replayed into a fresh controller and
// quantizer (lockstep, on another domain), give the recorded commands bit for bit.
// A lockstep replay goes frame by frame and sends the next frame once the fresh controller has
// answered the last, so the fresh stages see what the recorded ones saw, in the same order.
TEST(Replay, ObservationsIntoAFreshControllerGiveTheRecordedCommandsBitForBit) {
  const std::string dir = ft::fresh_dir("replay");
  const std::string file = dir + "/run.mcap";
  const std::string run = record_a_run(file, "5");

  const std::string fresh = ft::fresh_dir("fresh");
  const std::string other = "domain=" + std::to_string(ft::test_domain(1));
  ft::Spawned stages({"run", ft::config_path("sim.yaml"), "--only", "tracking_controller,quantizer_robust_law",
                      "--run-dir", fresh, "--force", "--set", other, "--set", "duration=5"});
  const ft::ProcessResult replay = ft::run_facetrack({"replay", file, "--domain", std::to_string(ft::test_domain(1)),
                                                      "--topics", "face_observation,robot_state", "--lockstep"});
  ASSERT_EQ(replay.exit_code, 0) << replay.output;
  EXPECT_NE(replay.output.find("replay: published "), std::string::npos) << replay.output;
  ASSERT_EQ(stages.finish(), 0) << stages.output();
  for (const char* topic : {"tracking_command", "wheel_command"}) {
    const std::string recorded = bytes_of(run + "/" + topic + ".csv");
    ASSERT_GT(recorded.size(), 1000u);
    const std::string got = bytes_of(fresh + "/" + topic + ".csv");
    EXPECT_TRUE(got == recorded) << topic << ": " << first_difference(got, recorded);
  }
}

// Each damaged or foreign file: one line naming the file and the first bad record, exit 2, and
// nothing published (the file is checked whole before replay joins the domain).
TEST(ReplayRefuses, ADamagedOrForeignFileWithOneLineAndNothingPublished) {
  const std::string dir = ft::fresh_dir("bad");
  auto refused = [&](const std::string& path) {
    const ft::ProcessResult r = ft::run_facetrack({"replay", path, "--domain", std::to_string(ft::test_domain())});
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    return r.output;
  };
  const std::string text = ft::write_file(dir, "text.mcap", "not a recording\n");
  EXPECT_EQ(refused(text), "facetrack: " + text + ": not an MCAP file (it does not start with the MCAP magic bytes)\n");

  const std::string foreign = dir + "/foreign.mcap";
  {
    mcap::Writer w(foreign, "another tool");
    w.schema({1, "sensor_msgs/msg/Image", "ros2msg", "uint32 height"});
    w.channel({1, 1, "/camera/image_raw", "cdr", {}});
    w.message({1, 0, 1, 1, std::string(8, '\0')});
  }
  EXPECT_EQ(
      refused(foreign),
      "facetrack: " + foreign + ": channel 1 (/camera/image_raw): not a facetrack topic (facetrack/<robot>/<topic>)\n");

  const std::string garbage = dir + "/garbage.mcap";
  {
    mcap::Writer w(garbage, "test");
    w.schema({1, "facetrack::msg::WheelCommand", "omgidl", "module facetrack {};"});
    w.channel({1, 1, "facetrack/r1/wheel_command", "cdr", {}});
    w.message({1, 41, 1, 1, std::string("\0\x01\0\0garbage", 11)});
  }
  EXPECT_EQ(refused(garbage), "facetrack: " + garbage +
                                  ": message 1 (sequence 41, on wheel_command): its 11 bytes are not one CDR-encoded "
                                  "facetrack::msg::WheelCommand; nothing was published\n");

  std::string cut = bytes_of(garbage);
  cut.resize(cut.size() - 30);
  const std::string truncated = ft::write_file(dir, "truncated.mcap", cut);
  EXPECT_NE(refused(truncated).find("(truncated)"), std::string::npos);
}

namespace {

// `node read.mjs FILE --indexed`: per topic suffix the messages read by time range, and per topic
// the statistics record's count.
struct Indexed {
  std::map<std::string, std::size_t> read, statistics;
  std::string err;
};
Indexed read_indexed(const std::string& reader, const std::string& file) {
  Indexed r;
  const std::string out = file + ".txt", err = file + ".err";
  EXPECT_EQ(std::system(("node " + reader + "/read.mjs " + file + " --indexed >" + out + " 2>" + err).c_str()), 0)
      << ft::read_file(err);
  r.err = ft::read_file(err);
  std::istringstream in(ft::read_file(out));
  for (std::string line; std::getline(in, line);) {
    const auto tab = line.find('\t');
    ++r.read[line.substr(line.rfind('/', tab) + 1, tab - line.rfind('/', tab) - 1)];
  }
  std::istringstream e(r.err);
  for (std::string line; std::getline(e, line);)
    if (line.rfind("statistics facetrack/", 0) == 0) {
      const auto colon = line.rfind(": ");
      const std::string topic = line.substr(0, colon);
      r.statistics[topic.substr(topic.rfind('/') + 1)] = std::stoul(line.substr(colon + 2));
    }
  return r;
}

std::uintmax_t size_of(const std::string& path) { return std::filesystem::file_size(path); }

}  // namespace

// 60 s of a real-time robot with its 10 Hz camera image, recorded three ways at once: zstd,
// uncompressed, and lz4 split every 20 s. Foxglove's McapIndexedReader opens each file by its
// index and reads every message of every topic back by time range, as many as the statistics
// record counts; the compressed file is at most half the uncompressed one; the split files hold
// the run between them.
TEST(RecordIndexed, ASixtySecondRunOpensByItsIndexAndCompressesToHalf) {
  const std::string dir = ft::fresh_dir("record_indexed");
  const std::string reader = ft::node_package("mcap_reader", dir + "/reader");
  ASSERT_FALSE(reader.empty()) << ft::read_file(dir + "/reader/npm.log");
  const std::string sim = ft::config_path("sim.yaml"), domain = ft::domain_setting();
  const std::string rt = "clock=realtime";  // as the run: record reads with the deployment's QoS
  ft::Spawned zstd({"record", sim, "-o", dir + "/zstd.mcap", "--set", domain, "--set", rt});
  ft::Spawned none({"record", sim, "-o", dir + "/none.mcap", "--set", domain, "--set", rt, "--compression", "none"});
  ft::Spawned split({"record", sim, "-o", dir + "/split.mcap", "--set", domain, "--set", rt, "--compression", "lz4",
                     "--split-duration", "20"});
  for (auto* r : {&zstd, &none, &split}) ASSERT_TRUE(r->read_until("recording 7 topics")) << r->output();
  ft::run_config("run", sim, "realtime_run", {"clock=realtime", "duration=60"});
  for (auto* r : {&zstd, &none, &split}) {
    ::kill(r->pid(), SIGINT);
    EXPECT_EQ(r->finish(), 0) << r->output();
  }
  const auto compressed = size_of(dir + "/zstd.mcap"), plain = size_of(dir + "/none.mcap");
  std::cout << "60 s with camera_image at 10 Hz: zstd " << compressed << " bytes, uncompressed " << plain << " bytes ("
            << 100.0 * static_cast<double>(compressed) / static_cast<double>(plain) << "%)\n";
  EXPECT_LE(compressed * 2, plain);

  const Indexed z = read_indexed(reader, dir + "/zstd.mcap");
  for (const char* topic : {"face_observation", "tracking_command", "wheel_command", "robot_state", "person_state",
                            "component_status", "camera_image"}) {
    SCOPED_TRACE(topic);
    EXPECT_GT(z.read.count(topic) ? z.read.at(topic) : 0u, 0u);
    EXPECT_EQ(z.read.count(topic) ? z.read.at(topic) : 0u, z.statistics.count(topic) ? z.statistics.at(topic) : 1u);
  }
  EXPECT_GE(z.read.count("face_observation") ? z.read.at("face_observation") : 0u, 1700u) << "30 Hz for 60 s";
  // What the uncompressed file holds, the split ones hold between them (each recorder has its own
  // readers, so each count is within a few messages of the others).
  std::size_t in_parts = 0, parts = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("split_", 0) != 0 || e.path().extension() != ".mcap") continue;
    ++parts;
    Indexed p = read_indexed(reader, e.path().string());
    for (const auto& [topic, n] : p.read) {
      EXPECT_EQ(n, p.statistics[topic]) << name << " " << topic;
      in_parts += n;
    }
  }
  // 60 s split every 20 s; the last statuses of the run's end may open a fourth.
  EXPECT_GE(parts, 3u);
  EXPECT_LE(parts, 4u);
  const Indexed whole = read_indexed(reader, dir + "/none.mcap");
  std::size_t total = 0;
  for (const auto& [topic, n] : whole.read) total += n;
  EXPECT_NEAR(static_cast<double>(in_parts), static_cast<double>(total), 0.01 * static_cast<double>(total));
}

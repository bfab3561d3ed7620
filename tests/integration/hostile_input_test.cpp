// What a hostile tester tried, each kind once: every one gets one line naming what was wrong and
// where, and exit code 2 (or the documented code), and nothing aborts, hangs, wraps around or
// destroys data. docs/reliability.md lists each case with its test.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "spawn.h"
#include "test_support.h"

namespace ft = facetrack::test;

namespace {

// A PNG whose header claims `width` x `height`, with a valid CRC on every chunk (zlib's CRC-32).
std::string png_claiming(std::uint32_t width, std::uint32_t height) {
  auto crc = [](const std::string& bytes) {
    std::uint32_t c = 0xFFFFFFFFu;
    for (const unsigned char b : bytes) {
      c ^= b;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    }
    return ~c;
  };
  auto be32 = [](std::uint32_t v) {
    return std::string{static_cast<char>(v >> 24), static_cast<char>(v >> 16), static_cast<char>(v >> 8),
                       static_cast<char>(v)};
  };
  auto chunk = [&](const std::string& type, const std::string& data) {
    return be32(static_cast<std::uint32_t>(data.size())) + type + data + be32(crc(type + data));
  };
  const std::string ihdr = be32(width) + be32(height) + std::string("\x08\x02\x00\x00\x00", 5);
  // A stored (uncompressed) zlib stream of one zero byte: enough for the decoder to reach the size.
  const std::string idat("\x78\x01\x01\x01\x00\xfe\xff\x00\x00\x01\x00\x01", 12);
  return std::string("\x89PNG\r\n\x1a\n", 8) + chunk("IHDR", ihdr) + chunk("IDAT", idat) + chunk("IEND", "");
}

// An alias bomb: each level a list of nine aliases of the level before (9^(level+1) values), one
// key a line, or all in one flow map (`flow`, for a --set value).
std::string alias_bomb(int levels, bool flow = false) {
  std::string text = flow ? "{" : "";
  for (int i = 0; i <= levels; ++i) {
    const std::string item = i == 0 ? "lol" : "*a" + std::to_string(i - 1);
    text += (flow && i > 0 ? ", " : "") + std::string("a") + std::to_string(i) + ": &a" + std::to_string(i) + " [";
    for (int k = 0; k < 9; ++k) text += (k ? ", " : "") + item;
    text += flow ? "]" : "]\n";
  }
  return flow ? text + "}" : text;
}

struct Hostile {
  using Args = std::function<std::vector<std::string>(const std::string& dir)>;
  using After = std::function<void(const std::string& dir)>;
  Hostile(const char* n, Args a, std::string e, int c = 2, After f = {})
      : name(n), args(std::move(a)), expected(std::move(e)), code(c), after(std::move(f)) {}
  // A refusal that names a line: LINE in `e` is the first line of DIR/`file` that starts with `marker`.
  Hostile(const char* n, Args a, std::string e, const char* file_name, const char* line_marker)
      : Hostile(n, std::move(a), std::move(e)) {
    file = file_name;
    marker = line_marker;
  }
  const char* name;
  Args args;             // makes what the case needs under `dir`; the arguments (CONFIG: config/sim.yaml)
  std::string expected;  // the one line, after "facetrack: "; DIR stands for the case's folder
  int code;
  After after;  // checks after the refusal (nothing destroyed), or empty
  const char* file = nullptr;
  const char* marker = nullptr;
};
void PrintTo(const Hostile& c, std::ostream* os) { *os << c.name; }

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  for (auto at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
    s.replace(at, from.size(), to);
  return s;
}

class HostileInput : public ::testing::TestWithParam<Hostile> {};

TEST_P(HostileInput, GetsOneLineNamingWhatAndWhereAndItsExitCode) {
  const std::string dir = ft::fresh_dir(std::string("hostile_") + GetParam().name);
  std::vector<std::string> args = GetParam().args(dir);
  for (auto& a : args)
    if (a == "CONFIG") a = ft::config_path("sim.yaml");
  const ft::ProcessResult r = ft::run_facetrack(args, 60);
  EXPECT_EQ(r.exit_code, GetParam().code) << r.output;
  std::string expected = replaced(GetParam().expected, "DIR", dir);
  if (GetParam().marker != nullptr)
    expected = replaced(expected, "LINE",
                        std::to_string(ft::line_of(ft::read_file(dir + "/" + GetParam().file), GetParam().marker)));
  EXPECT_EQ(r.output, "facetrack: " + expected + "\n");
  if (GetParam().after) GetParam().after(dir);
}

INSTANTIATE_TEST_SUITE_P(
    Kinds, HostileInput,
    ::testing::Values(
        // ---- configs that would hang or exhaust memory ----
        Hostile{"config_is_dev_zero",
                [](const std::string&) {
                  return std::vector<std::string>{"run", "/dev/zero"};
                },
                "/dev/zero: not a regular file (a device, a pipe or a socket), not a config file"},
        Hostile{"config_is_dev_urandom",
                [](const std::string&) {
                  return std::vector<std::string>{"config", "show", "/dev/urandom"};
                },
                "/dev/urandom: not a regular file (a device, a pipe or a socket), not a config file"},
        Hostile{"extends_a_name_too_long",  // the fuzzer's: a std::filesystem_error escaped the reader
                [](const std::string& dir) {
                  ft::write_file(dir, "long.yaml", "extends: " + std::string(300, 'a') + ".yaml\n");
                  return std::vector<std::string>{"config", "show", dir + "/long.yaml"};
                },
                "DIR/long.yaml:1: extends: cannot look at DIR/" + std::string(300, 'a') + ".yaml: File name too long"},
        Hostile{"config_of_2_mib",
                [](const std::string& dir) {
                  ft::write_file(dir, "big.yaml", std::string(2 << 20, '#'));
                  return std::vector<std::string>{"run", dir + "/big.yaml"};
                },
                "DIR/big.yaml: 2097152 bytes, more than a config file may have (1048576)"},
        Hostile{"alias_bomb",
                [](const std::string& dir) {
                  ft::write_file(dir, "bomb.yaml", alias_bomb(10));
                  return std::vector<std::string>{"run", dir + "/bomb.yaml"};
                },
                "DIR/bomb.yaml:6: a5: more than 100000 values once its aliases are expanded (an alias bomb?)"},
        Hostile{"alias_bomb_in_a_set",
                [](const std::string&) {
                  return std::vector<std::string>{"run", "CONFIG", "--set", "robot=" + alias_bomb(10, true)};
                },
                "--set robot: more than 100000 values once its aliases are expanded (an alias bomb?)"},
        // ---- configs taken as something else ----
        Hostile{"second_yaml_document",
                [](const std::string& dir) {
                  ft::write_file(dir, "two.yaml", ft::sim_config_with({}) + "---\nrobot: other\n");
                  return std::vector<std::string>{"run", dir + "/two.yaml"};
                },
                "DIR/two.yaml:LINE: a second YAML document (a config is one document: remove the '---' and what "
                "follows)",
                "two.yaml", "---"},
        Hostile{"width_past_2_to_the_32",
                [](const std::string&) {
                  return std::vector<std::string>{"run", "CONFIG", "--set", "camera.width=4294967616"};
                },
                "--set camera.width: must be an integer in [-2147483648, 2147483647], got '4294967616'"},
        Hostile{"width_of_2_to_the_32_names_itself_not_cx",
                [](const std::string& dir) {
                  ft::write_file(dir, "wide.yaml", ft::sim_config_with({{"  width:", "  width: 4294967296"}}));
                  return std::vector<std::string>{"run", dir + "/wide.yaml"};
                },
                "DIR/wide.yaml:LINE: camera.width: must be an integer in [-2147483648, 2147483647], got '4294967296'",
                "wide.yaml", "  width:"},
        Hostile{
            "seed_of_1e23",
            [](const std::string&) {
              return std::vector<std::string>{"run", "CONFIG", "--set", "components.camera_face_detector.seed=1e23"};
            },
            "--set components.camera_face_detector.seed: must be an integer in [0, 18446744073709551615], got "
            "'1e23'"},
        Hostile{"set_with_a_trailing_dot",
                [](const std::string&) {
                  return std::vector<std::string>{"run", "CONFIG", "--set", "camera.=1"};
                },
                "--set camera.: empty key in path"},
        // ---- the command line ----
        Hostile{"run_dir_empty",
                [](const std::string&) {
                  return std::vector<std::string>{"run", "CONFIG", "--run-dir", ""};
                },
                "--run-dir: the value is empty (see facetrack run --help)"},
        Hostile{"only_twice",
                [](const std::string&) {
                  return std::vector<std::string>{"run", "CONFIG", "--only", "tracking_controller,tracking_controller"};
                },
                "--only: 'tracking_controller' is named twice"},
        Hostile{"only_with_a_trailing_comma",
                [](const std::string&) {
                  return std::vector<std::string>{"run", "CONFIG", "--only", "tracking_controller,"};
                },
                "--only: an empty name in 'tracking_controller,'"},
        Hostile{"launch_only_the_driver_twice",
                [](const std::string&) {
                  return std::vector<std::string>{"launch", "CONFIG", "--only", "base_tilt_driver,base_tilt_driver"};
                },
                "--only: 'base_tilt_driver' is named twice"},
        Hostile{"replay_of_a_folder",
                [](const std::string& dir) {
                  return std::vector<std::string>{"replay", dir};
                },
                "DIR: is a folder, not an MCAP file"},
        Hostile{"replay_rate_and_fast",
                [](const std::string& dir) {
                  return std::vector<std::string>{"replay", dir + "/x.mcap", "--rate", "2", "--fast"};
                },
                "--rate and --fast: give one (--fast does not pace)"},
        Hostile{"replay_rate_1e9",
                [](const std::string& dir) {
                  return std::vector<std::string>{"replay", dir + "/x.mcap", "--rate", "1e9"};
                },
                "--rate: must be a number from 0.001 to 1000, got '1e9'"},
        Hostile{"replay_topics_empty",
                [](const std::string& dir) {
                  return std::vector<std::string>{"replay", dir + "/x.mcap", "--topics", ""};
                },
                "--topics: the value is empty (see facetrack replay --help)"},
        // ---- files that would be destroyed ----
        Hostile{"record_over_an_earlier_recording",
                [](const std::string& dir) {
                  ft::write_file(dir, "old.mcap", "an earlier recording");
                  return std::vector<std::string>{"record", "CONFIG", "-o", dir + "/old.mcap"};
                },
                "-o DIR/old.mcap: the file exists (an earlier recording?); give --force to replace it", 2,
                [](const std::string& dir) { EXPECT_EQ(ft::read_file(dir + "/old.mcap"), "an earlier recording"); }},
        Hostile{"record_to_dev_full",
                [](const std::string&) {
                  return std::vector<std::string>{"record", "CONFIG", "-o", "/dev/full", "--duration", "1"};
                },
                "/dev/full: cannot write: No space left on device"},
        Hostile{"emulate_over_a_file",
                [](const std::string& dir) {
                  ft::write_file(dir, "notes.txt", "someone's notes");
                  return std::vector<std::string>{"emulate", "create2", "--link", dir + "/notes.txt"};
                },
                "emulate create2: --link DIR/notes.txt: is a file, not a link: the emulator replaces only a link; "
                "give another --link",
                2, [](const std::string& dir) { EXPECT_EQ(ft::read_file(dir + "/notes.txt"), "someone's notes"); }},
        // ---- noisy refusals, now one line ----
        Hostile{"detect_a_file_that_is_not_a_video",
                [](const std::string& dir) {
                  ft::write_file(dir, "clip.mp4", "this is no video\n");
                  return std::vector<std::string>{"detect", dir + "/clip.mp4"};
                },
                "DIR/clip.mp4: cannot open as video"},
        Hostile{"detect_a_png_claiming_100000_px_a_side",
                [](const std::string& dir) {
                  ft::write_file(dir, "huge.png", png_claiming(100000, 100000));
                  return std::vector<std::string>{"detect", dir + "/huge.png"};
                },
                "DIR/huge.png: not a readable image: OpenCV refuses its header (pixels <= CV_IO_MAX_IMAGE_PIXELS)"}),
    [](const auto& case_info) { return std::string(case_info.param.name); });

// A run folder whose parent the user cannot read (a non-root user): one line naming the folder,
// not an uncaught std::filesystem error and exit 134.
TEST(HostileRunFolder, AnUnreadableParentIsOneLine) {
  if (::geteuid() != 0 || std::system("command -v setpriv >/dev/null") != 0)
    GTEST_SKIP() << "needs root to make a user that cannot read the folder (setpriv)";
  const std::string dir = ft::fresh_dir("locked");
  std::filesystem::create_directories(dir + "/locked");
  ::chmod(dir.c_str(), 0755);
  ::chmod((dir + "/locked").c_str(), 0700);
  // The config where that user can read it: a clone may sit in a folder only its owner can enter.
  for (const char* f : {"sim.yaml", "fastdds_loopback.xml"}) {
    std::filesystem::copy_file(ft::config_path(f), dir + "/" + f);
    ::chmod((dir + "/" + f).c_str(), 0644);
  }
  for (const char* command : {"run", "launch"}) {
    const ft::ProcessResult r = ft::run_facetrack_under(
        {"setpriv", "--reuid=65534", "--regid=65534", "--clear-groups"},
        {command, dir + "/sim.yaml", "--run-dir", dir + "/locked/run", "--set", ft::domain_setting()}, 60);
    EXPECT_EQ(r.exit_code, 2) << command << r.output;
    EXPECT_EQ(r.output, "facetrack: --run-dir " + dir + "/locked/run: cannot look into it: Permission denied\n")
        << command;
  }
}

// Rotated files (record_cap) are a run's too: a folder holding only them is refused, and --force
// removes them, so the new summary counts the new run's frames only.
TEST(HostileRunFolder, RotatedFilesCountAsARunAndGoWithForce) {
  const std::string run = ft::fresh_dir("rotated") + "/run";
  std::filesystem::create_directories(run);
  ft::write_file(run, "tracking_command.csv.1", "an earlier run's rows\n");
  const std::vector<std::string> args{"run",   ft::config_path("sim.yaml"), "--run-dir", run,
                                      "--set", ft::domain_setting(),        "--set",     "duration=1"};
  const ft::ProcessResult refused = ft::run_facetrack(args, 60);
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_EQ(refused.output,
            "facetrack: " + run + ": holds a run already (tracking_command.csv.1); give --force to overwrite it\n");
  std::vector<std::string> forced = args;
  forced.push_back("--force");
  const ft::ProcessResult r = ft::run_facetrack(forced, 60);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(std::filesystem::exists(run + "/tracking_command.csv.1"));
  EXPECT_NE(ft::read_file(run + "/summary.json").find("\"frames\": 30,"), std::string::npos)
      << ft::read_file(run + "/summary.json");
}

// replay hears SIGINT while it waits for readers, and says when nobody read: exit 1, nothing
// published, in one line. A file with nothing of the topics asked for is refused before any wait.
TEST(HostileReplay, WaitsForReadersWithinItsTimeoutAndHearsSigint) {
  // A recording of nine lockstep frames: states, commands and statuses (the fuzzer's seed).
  const std::string file = ft::source_dir() + "/tests/fuzz/corpus/fuzz_mcap/nine_frames_with_crc.mcap";
  const std::string alone = std::to_string(ft::test_domain(1));  // nobody reads there

  const ft::ProcessResult empty =
      ft::run_facetrack({"replay", file, "--domain", alone, "--topics", "camera_image"}, 30);
  EXPECT_EQ(empty.exit_code, 2) << empty.output;
  EXPECT_EQ(empty.output, "facetrack: replay: " + file + " holds no message of camera_image; nothing was published\n");

  const ft::ProcessResult timed_out =
      ft::run_facetrack({"replay", file, "--domain", alone, "--topics", "robot_state", "--timeout", "1"}, 30);
  EXPECT_EQ(timed_out.exit_code, 1) << timed_out.output;
  EXPECT_NE(timed_out.output.find("facetrack: replay: no reader of robot_state (robot sim_robot, domain " + alone +
                                  ") within 1 s (--timeout); nothing was published\n"),
            std::string::npos)
      << timed_out.output;

  ft::Spawned waiting({"replay", file, "--domain", alone});
  ASSERT_TRUE(waiting.read_until("replay: waiting up to 20 s for a reader of each topic")) << waiting.output();
  const auto asked = std::chrono::steady_clock::now();
  kill(waiting.pid(), SIGINT);
  EXPECT_EQ(waiting.finish(), 1) << waiting.output();
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - asked).count(), 2.0 * ft::kTimingSlack);
  EXPECT_NE(waiting.output().find("facetrack: replay: interrupted before anything was published\n"), std::string::npos)
      << waiting.output();
}

}  // namespace

// The supervisor's rules without processes: when a crash is restarted and after how long, how
// components are grouped into processes, which shared-memory files of a dead process go, and who
// of a distributed deployment's processes is the last one standing.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>

#include "facetrack/app/deployment.h"
#include "facetrack/app/runner.h"
#include "facetrack/app/supervisor.h"
#include "test_support.h"

namespace fa = facetrack::app;
namespace ft = facetrack::test;

namespace {

TEST(RestartPolicy, BacksOffDoublingAndGivesUpPastTheBudgetInTheWindow) {
  fa::LaunchConfig c;
  c.restart_delay = 0.1;
  c.restart_delay_max = 0.5;
  c.max_restarts = 4;
  c.restart_window = 60.0;
  fa::RestartPolicy p(c);
  EXPECT_DOUBLE_EQ(*p.on_crash(0.0), 0.1);
  EXPECT_DOUBLE_EQ(*p.on_crash(1.0), 0.2);
  EXPECT_DOUBLE_EQ(*p.on_crash(2.0), 0.4);
  EXPECT_DOUBLE_EQ(*p.on_crash(3.0), 0.5) << "capped at restart_delay_max";
  EXPECT_FALSE(p.on_crash(4.0).has_value()) << "a fifth crash within 60 s";
  EXPECT_EQ(p.restarts(), 4);
}

TEST(RestartPolicy, ForgetsCrashesOlderThanTheWindow) {
  fa::LaunchConfig c;
  c.max_restarts = 1;
  c.restart_window = 10.0;
  fa::RestartPolicy p(c);
  ASSERT_TRUE(p.on_crash(0.0).has_value());
  EXPECT_FALSE(p.on_crash(5.0).has_value());
  fa::RestartPolicy q(c);
  ASSERT_TRUE(q.on_crash(0.0).has_value());
  EXPECT_DOUBLE_EQ(*q.on_crash(10.5), c.restart_delay) << "the first crash has left the window";
}

TEST(RestartPolicy, NeverRestartsWhenRestartIsOff) {
  fa::LaunchConfig c;
  c.restart = false;
  fa::RestartPolicy p(c);
  EXPECT_FALSE(p.on_crash(0.0).has_value());
}

TEST(Groups, OneProcessPerComponentByDefaultOrAsGiven) {
  const std::vector<std::string> names{"a", "b", "c"};
  EXPECT_EQ(fa::parse_groups("", names), (std::vector<std::vector<std::string>>{{"a"}, {"b"}, {"c"}}));
  EXPECT_EQ(fa::parse_groups("a,c b", names), (std::vector<std::vector<std::string>>{{"a", "c"}, {"b"}}));
  EXPECT_EQ(ft::error_of([&] { fa::parse_groups("a,b", names); }), "component 'c' is in no group");
  EXPECT_EQ(ft::error_of([&] { fa::parse_groups("a,b b,c", names); }), "component 'b' is in two groups");
  EXPECT_EQ(ft::error_of([&] { fa::parse_groups("a,x b,c", names); }), "unknown component 'x' in group 'a,x'");
}

TEST(Groups, ABadGroupIsAConfigErrorNamingTheKey) {
  const std::string dir = ft::fresh_dir("groups");
  const std::string file = ft::write_file(dir, "bad.yaml",
                                          "extends: " + ft::config_path("sim.yaml") +
                                              "\nlaunch:\n  groups: \"camera_face_detector,tracking_controller\"\n");
  const std::string error = ft::error_of([&] { fa::load_deployment(file, {}); });
  EXPECT_NE(error.find("bad.yaml:3: launch.groups: component 'base_tilt_driver' is in no group"), std::string::npos)
      << error;
}

// A fake /dev/shm: a dead process's segment and port (nobody holds their locks) go with their
// files; a port another process still holds stays.
TEST(SharedMemory, OnlyFilesNobodyHoldsAreRemoved) {
  const std::string shm = ft::fresh_dir("shm");
  auto touch = [&](const std::string& name) { ft::write_file(shm, name, ""); };
  for (const char* f :
       {"fastrtps_0123456789abcdef", "fastrtps_0123456789abcdef_el", "fastrtps_port7411", "fastrtps_port7411_el",
        "sem.fastrtps_port7411_mutex", "fastrtps_port7413", "fastrtps_port7413_el"})
    touch(f);
  const int held = ::open((shm + "/fastrtps_port7413_el").c_str(), O_RDONLY);
  ASSERT_EQ(::flock(held, LOCK_SH), 0);
  const std::size_t removed =
      fa::remove_dead_shm({"fastrtps_0123456789abcdef_el", "fastrtps_port7411_el", "fastrtps_port7413_el"}, shm);
  EXPECT_EQ(removed, 5u);
  std::vector<std::string> left;
  for (const auto& e : std::filesystem::directory_iterator(shm)) left.push_back(e.path().filename().string());
  std::sort(left.begin(), left.end());
  EXPECT_EQ(left, (std::vector<std::string>{"fastrtps_port7413", "fastrtps_port7413_el"}));
  ::close(held);
}

TEST(SharedMemory, TheLocksAProcessHoldsAreFoundThroughProc) {
  const std::string shm = ft::fresh_dir("shm_proc");
  ft::write_file(shm, "fastrtps_port7415_el", "");
  ft::write_file(shm, "unrelated_el", "");
  const int a = ::open((shm + "/fastrtps_port7415_el").c_str(), O_RDONLY);
  const int b = ::open((shm + "/unrelated_el").c_str(), O_RDONLY);
  EXPECT_EQ(fa::shm_locks_of(::getpid(), shm), (std::set<std::string>{"fastrtps_port7415_el"}));
  ::close(a);
  ::close(b);
}

TEST(Presence, TheLastProcessToStopIsTheLastStanding) {
  const std::string dir = ft::fresh_dir("presence");
  auto driver = std::make_unique<fa::Presence>(dir, std::vector<std::string>{"base_tilt_driver"});
  fa::Presence camera(dir, {"camera_face_detector"});
  EXPECT_FALSE(camera.last_standing()) << "the driver is still running";
  EXPECT_TRUE(driver->last_standing());
}

}  // namespace

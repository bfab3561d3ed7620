// The hand-over primitives: the guarded queue drops its oldest sample when full (a slow loop sees
// fresh data, a listener never blocks), the history finds a state by capture time, and the
// throttle lets one warning through per period and counts the rest.
#include <gtest/gtest.h>

#include <filesystem>

#include <poll.h>
#include <signal.h>
#include <sys/inotify.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstring>
#include <memory>
#include <set>
#include <sstream>
#include <thread>

#include "facetrack/runtime/dds.h"
#include "facetrack/runtime/inbox.h"
#include "facetrack/runtime/log.h"
#include "facetrack/runtime/recorder.h"
#include "facetrack/runtime/topics.h"
#include "test_support.h"

namespace rt = facetrack::runtime;
namespace ft = facetrack::test;
namespace msg = facetrack::msg;

namespace {

struct Stamped {
  std::int64_t stamp = 0;
  std::int64_t stamp_ns() const { return stamp; }
};

TEST(GuardedQueue, KeepsOrderAndDropsTheOldestWhenFull) {
  rt::Wakeup wake;
  rt::GuardedQueue<int, 4> q(wake);
  for (int i = 0; i < 6; ++i) q.push(i);
  EXPECT_EQ(q.dropped(), 2u);
  int v = -1;
  for (int expected = 2; expected < 6; ++expected) {
    ASSERT_TRUE(q.pop(v));
    EXPECT_EQ(v, expected);
  }
  EXPECT_FALSE(q.pop(v));
}

TEST(GuardedQueue, PopLatestSkipsToTheNewest) {
  rt::Wakeup wake;
  rt::GuardedQueue<int, 8> q(wake);
  for (int i = 0; i < 5; ++i) q.push(i);
  int v = -1;
  ASSERT_TRUE(q.pop_latest(v));
  EXPECT_EQ(v, 4);
  EXPECT_EQ(q.dropped(), 4u);
  EXPECT_FALSE(q.pop(v));
}

TEST(Wakeup, APushFromAnotherThreadWakesTheWaiter) {
  rt::Wakeup wake;
  rt::GuardedQueue<int, 4> q(wake);
  std::uint64_t seen = wake.generation();
  std::thread producer([&] { q.push(42); });
  // Returns on the notify; the timeout only bounds a broken wake-up.
  wake.wait(seen, std::chrono::seconds(30));
  producer.join();
  int v = 0;
  EXPECT_TRUE(q.pop(v));
  EXPECT_EQ(v, 42);
}

TEST(History, FindsByStampAndForgetsTheOldest) {
  rt::History<Stamped, 3> h;
  EXPECT_EQ(h.latest(), nullptr);
  for (std::int64_t t : {10, 20, 30, 40}) h.push({t});
  EXPECT_EQ(h.find(10), nullptr);
  ASSERT_NE(h.find(20), nullptr);
  EXPECT_EQ(h.find(20)->stamp, 20);
  EXPECT_EQ(h.latest()->stamp, 40);
}

TEST(Throttle, OneMessagePerPeriodWithTheCountHeldBack) {
  rt::Throttle t(std::chrono::hours(1));
  std::uint64_t suppressed = 99;
  EXPECT_TRUE(t.allow(suppressed));
  EXPECT_EQ(suppressed, 0u);
  for (int i = 0; i < 5; ++i) EXPECT_FALSE(t.allow(suppressed));
  rt::Throttle fast(std::chrono::nanoseconds(0));
  EXPECT_TRUE(fast.allow(suppressed));
  EXPECT_TRUE(fast.allow(suppressed));
}

TEST(Topics, AreNamespacedByRobot) {
  EXPECT_EQ(rt::topic_name("alpha", rt::Topic<facetrack::msg::FaceObservation>::spec.suffix),
            "facetrack/alpha/face_observation");
  EXPECT_NE(rt::topic_name("alpha", "wheel_command"), rt::topic_name("beta", "wheel_command"));
  EXPECT_TRUE(rt::valid_robot_name("robot_7"));
  EXPECT_FALSE(rt::valid_robot_name(""));
  EXPECT_FALSE(rt::valid_robot_name("a/b"));
  EXPECT_FALSE(rt::valid_robot_name(std::string(33, 'a')));
}

// The topic table lists every topic once, with the columns its CSV file gets.
TEST(TopicTable, ListsEveryTopicOnceWithItsCsvColumns) {
  const auto& table = rt::topic_table();
  ASSERT_EQ(table.size(), 6u);
  std::set<std::string> suffixes;
  for (const auto& row : table) {
    EXPECT_TRUE(suffixes.insert(row.suffix).second) << row.suffix;
    EXPECT_EQ(row.columns.at(0), "stamp_ns") << row.suffix;
  }
  const auto& wheel = table[2];
  EXPECT_EQ(wheel.suffix, "wheel_command");
  EXPECT_EQ(wheel.type, "facetrack::msg::WheelCommand");
  EXPECT_EQ(wheel.publisher, "quantizer_robust_law");
  EXPECT_EQ(wheel.kind, rt::TopicKind::Command);
  const std::string dir = facetrack::test::fresh_dir("csv");
  {
    rt::CsvRecorder<facetrack::msg::WheelCommand> csv(dir);
    csv.write(facetrack::msg::WheelCommand{});
  }
  std::string header;
  for (const auto& c : wheel.columns) header += (header.empty() ? "" : ",") + c;
  const std::string text = facetrack::test::read_file(dir + "/wheel_command.csv");
  EXPECT_EQ(text.substr(0, text.find('\n')), header);
}

// A writer killed with SIGKILL leaves complete rows only, and what it recorded reaches the file
// within about a second, not only when a buffer fills.
TEST(CsvRecorder, AKilledWriterLeavesWholeRowsAndLosesAtMostASecond) {
  const std::string dir = facetrack::test::fresh_dir("killed_csv");
  const std::string path = dir + "/robot_state.csv";
  { rt::CsvRecorder<facetrack::msg::RobotState> create(dir); }  // the file exists, a header only, to watch
  const int watch = inotify_init1(IN_CLOEXEC);
  ASSERT_GE(watch, 0);
  ASSERT_GE(inotify_add_watch(watch, path.c_str(), IN_MODIFY), 0);
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    // Appending, as a restarted process does: the header is there already, so every write
    // watched below is rows.
    rt::CsvRecorder<facetrack::msg::RobotState> csv(dir, rt::RecordOptions{true, 0});
    for (std::uint32_t k = 0;; ++k) {  // a 200 Hz producer of ~50-byte rows: 64 KiB take over 6 s
      facetrack::msg::RobotState s;
      s.seq(k);
      s.z(k * 0.001);
      csv.write(s);
      usleep(5000);
    }
  }
  auto next_write = [&] {
    pollfd p{watch, POLLIN, 0};
    if (poll(&p, 1, 5000) != 1) return false;
    char events[4096];
    return read(watch, events, sizeof events) > 0;
  };
  ASSERT_TRUE(next_write()) << "nothing written within 5 s";
  const double first = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(next_write());
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  close(watch);
  EXPECT_LT(first, 3.0) << "the first rows waited " << first << " s";
  const std::string text = facetrack::test::read_file(path);
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n') << "a row cut short";
  std::istringstream lines(text);
  std::string line;
  std::getline(lines, line);  // header
  const auto columns = std::count(line.begin(), line.end(), ',');
  std::uint32_t expected = 0;
  while (std::getline(lines, line)) {
    ASSERT_EQ(std::count(line.begin(), line.end(), ','), columns) << line;
    EXPECT_EQ(std::stoul(line.substr(line.find(',') + 1)), expected++) << line;
  }
  EXPECT_GT(expected, 100u);
}

}  // namespace

namespace {

// A restarted process goes on after its predecessor's rows, with no second header.
// A write that fails part-way (the file size limit here, as a full disk would) leaves the file at
// its last whole row, ends its recording and is noted once in WriteFailures; later rows go
// nowhere. In a child process: the limit is the process's.
TEST(CsvRecorder, AFailedWriteCutsTheFileBackToItsLastWholeRowAndIsNotedOnce) {
  const std::string dir = facetrack::test::fresh_dir("failed_csv");
  const std::string path = dir + "/wheel_command.csv";
  constexpr rlim_t kLimit = 5000;  // bytes: the second flush crosses it
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::signal(SIGXFSZ, SIG_IGN);  // a write past the limit fails (EFBIG) instead of killing
    const rlimit limit{kLimit, kLimit};
    if (setrlimit(RLIMIT_FSIZE, &limit) != 0) _exit(10);
    rt::CsvRecorder<facetrack::msg::WheelCommand> csv(dir);
    for (std::uint32_t k = 0; k < 200; ++k) {
      facetrack::msg::WheelCommand c;
      c.seq(k);
      c.v_left(0.125);
      csv.write(c);
      if (k % 40 == 39) csv.flush();
    }
    csv.flush();
    const auto failures = rt::WriteFailures::all();
    if (failures.size() != 1) _exit(11);
    if (failures[0].path != path || failures[0].why != "File too large") _exit(12);
    _exit(0);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "10: no limit; 11: not noted once; 12: the wrong file or reason";
  const std::string text = facetrack::test::read_file(path);
  ASSERT_FALSE(text.empty());
  EXPECT_LE(text.size(), kLimit);
  EXPECT_EQ(text.back(), '\n') << "cut back to a whole row";
  const facetrack::test::Csv rows = facetrack::test::read_csv(path);
  ASSERT_GT(rows.rows, 40u) << "the first flush's rows are kept";
  // Every row the write reached whole is kept: the cut is at the last newline the limit let through.
  const std::size_t row_bytes = (text.size() - text.find('\n') - 1) / rows.rows;
  EXPECT_GT(text.size() + row_bytes, kLimit) << "cut back further than the last whole row";
  for (std::size_t i = 0; i < rows.rows; ++i) EXPECT_EQ(rows["seq"][i], static_cast<double>(i));
}

TEST(CsvRecorder, AppendingGoesOnAfterThePredecessorsRows) {
  const std::string dir = facetrack::test::fresh_dir("append_csv");
  for (bool append : {false, true}) {
    rt::CsvRecorder<facetrack::msg::WheelCommand> csv(dir, rt::RecordOptions{append, 0});
    facetrack::msg::WheelCommand c;
    c.seq(append ? 2 : 1);
    csv.write(c);
  }
  const facetrack::test::Csv rows = facetrack::test::read_csv(dir + "/wheel_command.csv");
  ASSERT_EQ(rows.rows, 2u);
  EXPECT_EQ(rows["seq"], (std::vector<double>{1, 2}));
}

// With a cap, the file rotates to .1 and starts again with its header: the two files never hold
// more than about twice the cap, and the newest rows are kept.
TEST(CsvRecorder, RotatesAtItsCapKeepingTheNewestRows) {
  const std::string dir = facetrack::test::fresh_dir("rotate_csv");
  const std::string path = dir + "/wheel_command.csv";
  constexpr std::uint64_t kCap = 4096;
  {
    rt::CsvRecorder<facetrack::msg::WheelCommand> csv(dir, rt::RecordOptions{false, kCap});
    for (std::uint32_t k = 0; k < 2000; ++k) {
      facetrack::msg::WheelCommand c;
      c.seq(k);
      csv.write(c);
      if (k % 10 == 9) csv.flush();  // as the once-a-second flush would
    }
  }
  ASSERT_TRUE(std::filesystem::exists(path + ".1"));
  EXPECT_LE(std::filesystem::file_size(path), kCap);
  EXPECT_LE(std::filesystem::file_size(path + ".1"), kCap);
  const facetrack::test::Csv now = facetrack::test::read_csv(path);
  const facetrack::test::Csv older = facetrack::test::read_csv(path + ".1");
  ASSERT_GT(now.rows, 0u);
  EXPECT_EQ(now["seq"].back(), 1999.0) << "the newest row is kept";
  EXPECT_EQ(older["seq"].back() + 1.0, now["seq"].front()) << "no row lost between the two files";
}

}  // namespace

// Every Reader takes its samples through CheckedType: bytes that are not the type's (the input
// fuzzing found, which makes the generated code throw; a truncated sample) are refused and
// marked, and a real sample still reads.
TEST(RuntimeChecks, CheckedTypeRefusesBytesThatAreNotItsTypeWithoutThrowing) {
  using Checked = rt::CheckedType<msg::TrackingCommandPubSubType>;
  Checked type;
  const auto payload_of = [](const std::string& bytes) {
    auto p = std::make_unique<eprosima::fastrtps::rtps::SerializedPayload_t>(static_cast<std::uint32_t>(bytes.size()));
    std::memcpy(p->data, bytes.data(), bytes.size());
    p->length = static_cast<std::uint32_t>(bytes.size());
    return p;
  };
  msg::TrackingCommand sample;
  const std::string found =
      ft::read_file(ft::source_dir() + "/tests/fuzz/corpus/fuzz_tracking_command/crash-bad_encapsulation_throws");
  ASSERT_FALSE(found.empty());
  Checked::refused() = false;
  EXPECT_FALSE(type.deserialize(payload_of(found).get(), &sample));
  EXPECT_TRUE(Checked::refused());
  Checked::refused() = false;
  EXPECT_FALSE(type.deserialize(payload_of(std::string("\x00\x01\x00\x00\x01\x02\x03\x04", 8)).get(), &sample));
  EXPECT_TRUE(Checked::refused());

  msg::TrackingCommand real;
  real.seq(7);
  real.v(0.25);
  eprosima::fastrtps::rtps::SerializedPayload_t p(type.m_typeSize);
  ASSERT_TRUE(type.serialize(&real, &p));
  Checked::refused() = false;
  EXPECT_TRUE(type.deserialize(&p, &sample));
  EXPECT_FALSE(Checked::refused());
  EXPECT_EQ(sample.seq(), 7u);
  EXPECT_EQ(sample.v(), 0.25);
}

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
#include <cmath>
#include <csignal>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <thread>

#include "facetrack/runtime/csv_table.h"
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

// The topic table lists every topic once, with the columns its CSV file gets, a pipeline component
// (or every one) as its publisher, and pipeline components as its readers; what a component may
// read (its inputs, its DDS permissions) is exactly the topics that name it.
TEST(TopicTable, ListsEveryTopicOnceWithItsCsvColumnsWriterAndReaders) {
  const auto& table = rt::topic_table();
  const auto& pipeline = rt::pipeline_components();
  const auto in_pipeline = [&](const std::string& name) {
    return std::find(pipeline.begin(), pipeline.end(), name) != pipeline.end();
  };
  std::set<std::string> suffixes;
  std::map<std::string, std::set<std::string>> reads;
  for (const auto& row : table) {
    EXPECT_TRUE(suffixes.insert(row.suffix).second) << row.suffix;
    EXPECT_EQ(row.columns.at(0), "stamp_ns") << row.suffix;
    EXPECT_TRUE(in_pipeline(row.publisher) || row.publisher == rt::kEveryComponent) << row.suffix;
    EXPECT_EQ(&rt::topic_info(row.suffix), &row);
    for (const auto& reader : row.readers) {
      EXPECT_TRUE(in_pipeline(reader)) << row.suffix << ": reader " << reader;
      EXPECT_NE(reader, row.publisher) << row.suffix;
      reads[reader].insert(row.suffix);
    }
  }
  for (const auto& name : pipeline) {
    const auto& listed = rt::topics_read_by(name);
    EXPECT_EQ(std::set<std::string>(listed.begin(), listed.end()), reads[name]) << name;
    EXPECT_FALSE(listed.empty()) << name << " reads nothing";
  }
  EXPECT_TRUE(rt::topics_read_by("observer").empty());
  EXPECT_THROW(rt::topic_info("no_such_topic"), std::out_of_range);
  const auto& wheel = rt::topic_info("wheel_command");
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

// The run folder's CSV reader reads back what the recorder wrote, free text included: a comma, a
// quote or a line break in a stranger's last_error stays in its one field of its one row.
TEST(CsvTable, ReadsBackTheRecordersFreeTextWithCommasQuotesAndLineBreaks) {
  const std::string dir = facetrack::test::fresh_dir("csv_text");
  const std::string error = "a \"quoted\" name, a comma\nand a second line";
  {
    rt::CsvRecorder<facetrack::msg::ComponentStatus> csv(dir);
    facetrack::msg::ComponentStatus st;
    st.stamp_ns(7);
    st.name("base_tilt_driver");
    st.last_error(error);
    csv.write(st);
    st.stamp_ns(8);
    st.last_error("");
    csv.write(st);
  }
  const auto t = rt::CsvTable::read(dir + "/component_status.csv", {rt::topic_info("component_status").columns});
  ASSERT_EQ(t.rows, 2u);
  EXPECT_EQ(t.skipped, 0u);
  EXPECT_EQ(t.text("last_error")[0], "a \"quoted\" name, a comma and a second line");
  EXPECT_EQ(t.text("last_error")[1], "");
  EXPECT_EQ(t.text("name")[1], "base_tilt_driver");
  EXPECT_EQ(t["stamp_ns"][1], 8.0);
  EXPECT_TRUE(std::isnan(t["last_error"][0])) << "text is no number";
}

// A column the reader needs and the file lacks is one line naming the file and the column, never
// another column read in its place; an unknown column asked for later says the same.
TEST(CsvTable, RefusesAFileWithoutARequiredColumnAndNamesIt) {
  const std::string dir = facetrack::test::fresh_dir("csv_columns");
  const std::string path = dir + "/tracking_command.csv";
  std::ofstream(path) << "stamp_ns,seq,x_error\n1,2,3\n";
  const auto required = rt::topic_info("tracking_command").columns;
  EXPECT_EQ(facetrack::test::error_of([&] { rt::CsvTable::read(path, {required}); }),
            path + ":1: no column 'compute_ns' (a file of another version, or not this topic's?)");
  const auto loose = rt::CsvTable::read(path);
  EXPECT_EQ(loose["x_error"][0], 3.0);
  EXPECT_EQ(facetrack::test::error_of([&] { (void)loose["x_e"]; }), path + ": no column 'x_e'");
  std::ofstream(path) << "stamp_ns,seq,seq\n";
  EXPECT_EQ(facetrack::test::error_of([&] { rt::CsvTable::read(path); }), path + ":1: column 'seq' is named twice");
  std::ofstream(path) << "";
  EXPECT_EQ(facetrack::test::error_of([&] { rt::CsvTable::read(path); }), path + ": empty: no header line");
  EXPECT_EQ(facetrack::test::error_of([&] { rt::CsvTable::read(dir + "/none.csv"); }), dir + "/none.csv: cannot open");
}

// Rows cut short are skipped and counted (strict: refused with the line); a rotated file's older
// generation comes first.
TEST(CsvTable, SkipsRowsCutShortAndReadsARotatedFileOldestFirst) {
  const std::string dir = facetrack::test::fresh_dir("csv_rows");
  const std::string path = dir + "/x.csv";
  std::ofstream(path + ".1") << "a,b\n1,10\n2,20\n";
  std::ofstream(path) << "a,b\n3,30\n4\n5,50,500\n\"6,60\n";
  const auto t = rt::CsvTable::read(path, {{}, false, true});
  EXPECT_EQ(t["a"], (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(t.skipped, 3u);
  EXPECT_EQ(rt::CsvTable::read(path).rows, 1u) << "not rotated: the current file only";
  EXPECT_EQ(facetrack::test::error_of([&] {
              rt::CsvTable::read(path, {{}, true, false});
            }),
            path + ":3: 1 of 2 columns (a row cut short?)");
  std::ofstream(path + ".1") << "a,c\n1,10\n";
  EXPECT_EQ(facetrack::test::error_of([&] {
              rt::CsvTable::read(path, {{}, false, true});
            }),
            path + ":1: its header differs from " + path + ".1's");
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
  EXPECT_EQ(rows.skipped, 0u) << "no row cut short";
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

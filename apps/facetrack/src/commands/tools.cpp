// facetrack topics, echo, hz and status: watch any facetrack deployment on a domain, built on the
// runtime's topic table (topics.h) and discovery (discovery.h). Each joins the domain with its
// own participant and observer QoS (Participant::observer_qos), so it matches lockstep and
// real-time deployments alike and changes nothing in them.
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cinttypes>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "facetrack/app/cli.h"
#include "facetrack/app/keystore.h"
#include "facetrack/app/tools.h"
#include "facetrack/runtime/component.h"
#include "facetrack/runtime/dds.h"
#include "facetrack/runtime/security.h"
#include "facetrack/runtime/topics.h"

namespace facetrack::app {

namespace {

using Clock = std::chrono::steady_clock;

const char* kCommonOptions =
    "  --domain N          the DDS domain id, 0..232 (default 0)\n"
    "  --profile FILE      the Fast DDS XML profiles file (default: config/fastdds_loopback.xml)\n"
    "  --robot NAME        the robot (default: the one robot that publishes the topic)\n"
    "  --timeout S         s to wait for discovery before giving up (default 5)\n"
    "  --keystore DIR      join a secure deployment with DIR's tools identity (facetrack keystore)\n"
    "  -h, --help          show this text\n";

std::atomic<bool> interrupted{false};
void on_interrupt(int) { interrupted.store(true); }

// The options every tool shares, as given.
struct Common {
  std::string domain = "0", profile, robot, timeout = "5", keystore;
};

Options& declare(Options& o, Common& c) {
  return o.value("--domain", c.domain)
      .value("--profile", c.profile)
      .value("--robot", c.robot)
      .value("--timeout", c.timeout)
      .value("--keystore", c.keystore);
}

}  // namespace

double seconds_of(const std::string& option, const std::string& text, double low, double high) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used == text.size() && std::isfinite(v) && v >= low && v <= high) return v;
  } catch (...) {
  }
  std::ostringstream rule;
  rule << option << ": must be a number of seconds from " << low << " to " << high << ", got '" << text << "'";
  throw UsageError{rule.str()};
}

void use_keystore(runtime::DdsSettings& dds, const std::string& keystore, const std::string& robot,
                  const std::string& identity) {
  try {
    for (const auto& warning :
         runtime::security::check(keystore, identity, runtime::security::Mode::On, {dds.domain, robot}))
      std::cerr << "facetrack: warning: " << warning << "\n";
  } catch (const runtime::security::SecurityError& e) {
    throw UsageError{std::string("--keystore ") + e.what()};
  }
  dds.keystore = std::filesystem::absolute(keystore).lexically_normal().string();
  dds.identity = identity;
}

std::optional<Joined> join_deployment(const std::string& config, const std::vector<std::string>& overrides,
                                      std::string keystore, const std::string& identity) {
  Joined j;
  try {
    j.deployment = load_deployment(config, overrides);
  } catch (const config::ConfigError& e) {
    std::cerr << "facetrack: " << e.what() << "\n";
    return std::nullopt;
  }
  const Deployment& d = j.deployment;
  if (keystore.empty() && d.secure != runtime::security::Mode::Off) keystore = d.keystore;
  j.ctx = d.context("");
  if (!keystore.empty()) use_keystore(j.ctx.dds, keystore, d.robot, identity);
  return j;
}

namespace {

// A watch on one domain: the tool's participant, checked options.
struct Watch {
  runtime::DdsSettings dds;
  std::string robot;  // "" when not given
  double timeout = 5.0;
  std::unique_ptr<runtime::Participant> participant;
};

Watch open_watch(const std::string& command, const Common& c) {
  Watch w;
  int domain = -1;
  try {
    std::size_t used = 0;
    domain = std::stoi(c.domain, &used);
    if (used != c.domain.size()) domain = -1;
  } catch (...) {
  }
  if (domain < 0 || domain > 232)
    throw UsageError{"--domain: must be an integer from 0 to 232, got '" + c.domain + "'"};
  if (!c.robot.empty() && !runtime::valid_robot_name(c.robot))
    throw UsageError{"--robot: must be 1 to 32 letters, digits or '_', got '" + c.robot + "'"};
  w.timeout = seconds_of("--timeout", c.timeout, 0.0, 3600.0);
  w.dds.domain = domain;
  w.dds.profile_file = c.profile.empty() ? default_profile_file() : c.profile;
  const std::string bad = runtime::profile_file_error(w.dds.profile_file);
  if (!bad.empty()) throw UsageError{"--profile " + bad};
  w.dds.robot = c.robot.empty() ? "observer" : c.robot;
  w.dds.announcement_period = 0.25;
  w.robot = c.robot;
  if (!c.keystore.empty()) use_keystore(w.dds, c.keystore, c.robot);
  try {
    w.participant = std::make_unique<runtime::Participant>(w.dds, command, false);
  } catch (const runtime::DdsError& e) {
    throw UsageError{std::string("--profile ") + e.what()};
  }
  return w;
}

std::string known_topics() {
  std::string list;
  for (const auto& t : runtime::topic_table()) list += (list.empty() ? "" : ", ") + t.suffix;
  return list;
}

// The table row of TOPIC: a suffix ("wheel_command") or a whole name ("facetrack/r1/wheel_command",
// which also names the robot).
const runtime::TopicInfo& find_topic(const std::string& command, const std::string& topic, std::string& robot) {
  std::string suffix = topic;
  if (topic.rfind("facetrack/", 0) == 0) {
    const auto slash = topic.find('/', 10);
    if (slash != std::string::npos) {
      const std::string named = topic.substr(10, slash - 10);
      if (!robot.empty() && robot != named)
        throw UsageError{command + ": topic " + topic + " is not robot " + robot + "'s (--robot)"};
      robot = named;
      suffix = topic.substr(slash + 1);
    }
  }
  for (const auto& t : runtime::topic_table())
    if (t.suffix == suffix) return t;
  throw UsageError{command + ": unknown topic '" + topic + "' (topics: " + known_topics() + ")"};
}

// The robots whose `suffix` topic has a writer; waits up to the timeout for the first one.
std::vector<std::string> robots_publishing(Watch& w, const std::string& suffix) {
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(w.timeout));
  while (true) {
    std::set<std::string> robots;
    for (const auto& e : w.participant->discovery().endpoints()) {
      if (!e.writer || e.topic.rfind("facetrack/", 0) != 0) continue;
      const auto slash = e.topic.find('/', 10);
      if (slash == std::string::npos || e.topic.substr(slash + 1) != suffix) continue;
      const std::string robot = e.topic.substr(10, slash - 10);
      if (w.robot.empty() || robot == w.robot) robots.insert(robot);
    }
    if (!robots.empty() || interrupted.load()) return {robots.begin(), robots.end()};
    if (!w.participant->discovery().wait_for_change(deadline) && Clock::now() >= deadline) return {};
  }
}

// The one robot to watch for `suffix`, or a refusal that says why there is none.
std::string pick_robot(const std::string& command, Watch& w, const std::string& suffix) {
  const auto robots = robots_publishing(w, suffix);
  const std::string name = runtime::topic_name(w.robot.empty() ? "*" : w.robot, suffix);
  if (robots.empty()) {
    std::ostringstream why;
    why << command << ": no writer of " << name << " on domain " << w.dds.domain << " within " << w.timeout << " s";
    throw NothingFound{why.str()};
  }
  if (robots.size() > 1) {
    std::string list;
    for (const auto& r : robots) list += (list.empty() ? "" : ", ") + r;
    throw UsageError{command + ": several robots publish " + suffix + " on domain " + std::to_string(w.dds.domain) +
                     ": " + list + " (pick one with --robot)"};
  }
  return robots.front();
}

// TOPIC's table row; `w` joins the domain and `robot` is the one robot that publishes it.
const runtime::TopicInfo& watch_topic(const std::string& command, Common c, const std::string& topic, Watch& w,
                                      std::string& robot) {
  robot = c.robot;
  const auto& info = find_topic(command, topic, robot);
  c.robot = robot;
  catch_interrupts();
  w = open_watch(command, c);
  robot = pick_robot(command, w, info.suffix);
  return info;
}

// One sample as YAML (a document per sample) or a JSON line; enums and booleans as numbers, as
// in the CSV files.
struct SampleText {
  bool json = false;
  std::string out;
  bool first = true;

  template <class T>
  void operator()(const char* name, const T& v) {
    if (json) {
      out += first ? "{\"" : ",\"";
      out += name;
      out += "\":";
    } else {
      out += name;
      out += ": ";
    }
    first = false;
    put(v);
    if (!json) out += '\n';
  }

  template <class T>
  void put(const T& v) {
    char text[64];
    if constexpr (std::is_same_v<T, bool>) {
      out += v ? "1" : "0";
    } else if constexpr (std::is_enum_v<T>) {
      out += std::to_string(static_cast<int>(v));
    } else if constexpr (std::is_floating_point_v<T>) {
      if (std::isnan(v))
        out += json ? "null" : ".nan";
      else if (std::isinf(v))
        out += json ? "null" : (v > 0 ? ".inf" : "-.inf");
      else {
        std::snprintf(text, sizeof text, "%.17g", static_cast<double>(v));
        out += text;
      }
    } else if constexpr (std::is_same_v<T, const char*>) {
      quoted(v);
    } else if constexpr (!std::is_arithmetic_v<T>) {
      quoted(v.c_str());
    } else if constexpr (std::is_signed_v<T>) {
      out += std::to_string(static_cast<long long>(v));
    } else {
      out += std::to_string(static_cast<unsigned long long>(v));
    }
  }

  void quoted(const char* s) {
    out += '"';
    for (; *s != '\0'; ++s) {
      const unsigned char c = static_cast<unsigned char>(*s);
      if (c == '"' || c == '\\') {
        out += '\\';
        out += static_cast<char>(c);
      } else if (c < 0x20) {
        char esc[8];
        std::snprintf(esc, sizeof esc, "\\u%04x", c);
        out += esc;
      } else {
        out += static_cast<char>(c);
      }
    }
    out += '"';
  }
};

// Calls f(sample-type tag) for the topic with this suffix: f(const Msg&).
template <class F>
void with_topic_type(const std::string& suffix, F&& f) {
  runtime::for_each_topic([&](const auto& sample) {
    using Msg = std::decay_t<decltype(sample)>;
    if (suffix == runtime::Topic<Msg>::spec.suffix) f(sample);
  });
}

// Waits until `done()`, an interrupt, or `until` (Clock::time_point::max(): no end).
template <class Done>
void wait_until(std::mutex& mutex, std::condition_variable& cv, Done done, Clock::time_point until) {
  std::unique_lock<std::mutex> lock(mutex);
  while (!done() && !interrupted.load() && Clock::now() < until)
    cv.wait_until(lock, std::min(until, Clock::now() + std::chrono::milliseconds(100)));
}

const char* kEchoUsage =
    "usage: facetrack echo TOPIC [--json] [--count N] [options]\n"
    "\n"
    "Prints every sample of TOPIC (a name from docs/topics.md, such as wheel_command, or a whole\n"
    "name, facetrack/<robot>/wheel_command) as a YAML document, or as one JSON object per line with\n"
    "--json; the fields are the CSV columns. Stops after --count samples, or at SIGINT.\n"
    "\n"
    "options:\n"
    "  --json              one JSON object per line\n"
    "  --count N           stop after N samples (default: never)\n";

const char* kHzUsage =
    "usage: facetrack hz TOPIC [--duration S] [options]\n"
    "\n"
    "Measures the rate of TOPIC and the gaps between its samples as they arrive: a line per\n"
    "second, and a summary (rate, and the gaps' min, median, p99 and max) at the end of --duration\n"
    "or at SIGINT.\n"
    "\n"
    "options:\n"
    "  --duration S        s to measure once the first sample is in (default: until SIGINT)\n";

const char* kStatusUsage =
    "usage: facetrack status [options]\n"
    "\n"
    "Shows each component's last ComponentStatus as a table: state, samples in, out and dropped,\n"
    "warnings, device errors, the status's age and the last error. Waits for the status of every\n"
    "component discovery shows, at most --timeout.\n"
    "\n"
    "options:\n";

const char* kTopicsUsage =
    "usage: facetrack topics [options]\n"
    "\n"
    "Lists the topics on the domain (only the robot's with --robot), each with its type and its\n"
    "writers and readers, named by participant, host and process. Listens to discovery for\n"
    "--timeout (there is no moment at which discovery is complete).\n"
    "\n"
    "options:\n";

std::string usage(const char* head) { return std::string(head) + kCommonOptions; }

std::uint64_t count_of(const std::string& text) {
  try {
    std::size_t used = 0;
    const unsigned long long v = std::stoull(text, &used);
    if (used == text.size() && v > 0 && text[0] != '-') return v;
  } catch (...) {
  }
  throw UsageError{"--count: must be a whole number above 0, got '" + text + "'"};
}

int echo(const std::vector<std::string>& args) {
  Common c;
  std::string topic, count_text;
  bool json = false;
  const std::string text = usage(kEchoUsage);
  Options o("echo", text.c_str(), args);
  declare(o, c).positional("TOPIC", topic).flag("--json", json).value("--count", count_text);
  if (!o.parse()) return 0;
  const std::uint64_t limit = count_text.empty() ? 0 : count_of(count_text);
  std::string robot;
  Watch w;
  const auto& info = watch_topic("echo", c, topic, w, robot);

  std::mutex mutex;
  std::condition_variable cv;
  std::uint64_t printed = 0;
  bool ended = false;
  with_topic_type(info.suffix, [&](const auto& sample) {
    using Msg = std::decay_t<decltype(sample)>;
    runtime::Reader<Msg> reader(
        *w.participant,
        [&](const Msg& s) {
          std::lock_guard<std::mutex> lock(mutex);
          if (ended) return;
          SampleText t;
          t.json = json;
          if (!json) t.out = "---\n";
          runtime::Topic<Msg>::fields(s, t);
          t.out += json ? "}\n" : "";
          std::fwrite(t.out.data(), 1, t.out.size(), stdout);
          std::fflush(stdout);
          ended = limit != 0 && ++printed >= limit;
          if (ended) cv.notify_all();
        },
        runtime::ReaderRole::Observer, robot);
    wait_until(
        mutex, cv, [&] { return ended; }, Clock::time_point::max());
    std::lock_guard<std::mutex> lock(mutex);
    ended = true;
  });
  return 0;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  // The nearest rank; p = 0 is the smallest (a negative double cast to size_t would be undefined:
  // UBSan found it).
  const double rank = std::ceil(p * static_cast<double>(v.size()));
  const std::size_t i = rank <= 1.0 ? 0 : static_cast<std::size_t>(rank) - 1;
  return v[std::min(i, v.size() - 1)];
}

int hz(const std::vector<std::string>& args) {
  Common c;
  std::string topic, duration_text;
  const std::string text = usage(kHzUsage);
  Options o("hz", text.c_str(), args);
  declare(o, c).positional("TOPIC", topic).value("--duration", duration_text);
  if (!o.parse()) return 0;
  const double duration = duration_text.empty() ? 0.0 : seconds_of("--duration", duration_text, 0.1, 86400.0);
  std::string robot;
  Watch w;
  const auto& info = watch_topic("hz", c, topic, w, robot);
  const std::string name = runtime::topic_name(robot, info.suffix);

  std::mutex mutex;
  std::condition_variable cv;
  std::vector<Clock::time_point> arrivals;
  arrivals.reserve(1 << 16);
  with_topic_type(info.suffix, [&](const auto& sample) {
    using Msg = std::decay_t<decltype(sample)>;
    runtime::Reader<Msg> reader(
        *w.participant,
        [&](const Msg&) {
          std::lock_guard<std::mutex> lock(mutex);
          arrivals.push_back(Clock::now());
          cv.notify_all();
        },
        runtime::ReaderRole::Observer, robot);
    // The first sample, within the timeout.
    const auto first_by =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(w.timeout));
    wait_until(
        mutex, cv, [&] { return !arrivals.empty(); }, first_by);
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (arrivals.empty() && !interrupted.load()) {
        std::ostringstream why;
        why << "hz: " << name << " has a writer but sent nothing within " << w.timeout << " s";
        throw NothingFound{why.str()};
      }
    }
    const Clock::time_point start = Clock::now();
    const Clock::time_point end =
        duration > 0 ? start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(duration))
                     : Clock::time_point::max();
    std::size_t reported = 0;
    for (Clock::time_point next = start + std::chrono::seconds(1); !interrupted.load() && Clock::now() < end;
         next += std::chrono::seconds(1)) {
      wait_until(
          mutex, cv, [] { return false; }, std::min(next, end));
      std::lock_guard<std::mutex> lock(mutex);
      const std::size_t n = arrivals.size() - reported;
      reported = arrivals.size();
      if (Clock::now() >= next)
        std::printf("%s: %zu samples in the last second\n", name.c_str(), n), std::fflush(stdout);
    }
  });
  std::vector<double> gaps;
  std::lock_guard<std::mutex> lock(mutex);
  for (std::size_t i = 1; i < arrivals.size(); ++i)
    gaps.push_back(std::chrono::duration<double, std::milli>(arrivals[i] - arrivals[i - 1]).count());
  const double span =
      arrivals.size() > 1 ? std::chrono::duration<double>(arrivals.back() - arrivals.front()).count() : 0.0;
  const double rate = span > 0 ? static_cast<double>(arrivals.size() - 1) / span : 0.0;
  std::printf("%s: %zu samples, %.2f Hz; gaps: min %.2f ms, median %.2f ms, p99 %.2f ms, max %.2f ms\n", name.c_str(),
              arrivals.size(), rate, gaps.empty() ? 0.0 : percentile(gaps, 0.0), percentile(gaps, 0.5),
              percentile(gaps, 0.99), percentile(gaps, 1.0));
  return 0;
}

int status(const std::vector<std::string>& args) {
  Common c;
  const std::string text = usage(kStatusUsage);
  Options o("status", text.c_str(), args);
  if (!declare(o, c).parse()) return 0;
  catch_interrupts();
  Watch w = open_watch("status", c);
  const std::string suffix = runtime::Topic<msg::ComponentStatus>::spec.suffix;
  const auto robots = robots_publishing(w, suffix);
  if (robots.empty()) {
    std::ostringstream why;
    why << "status: no component publishes " << runtime::topic_name(w.robot.empty() ? "*" : w.robot, suffix)
        << " on domain " << w.dds.domain << " within " << w.timeout << " s";
    throw NothingFound{why.str()};
  }
  std::mutex mutex;
  std::condition_variable cv;
  std::map<std::pair<std::string, std::string>, msg::ComponentStatus> last;  // (robot, component)
  std::vector<std::unique_ptr<runtime::Reader<msg::ComponentStatus>>> readers;
  for (const auto& robot : robots)
    readers.push_back(std::make_unique<runtime::Reader<msg::ComponentStatus>>(
        *w.participant,
        [&, robot](const msg::ComponentStatus& s) {
          std::lock_guard<std::mutex> lock(mutex);
          last[{robot, std::string(s.name().c_str())}] = s;
          cv.notify_all();
        },
        runtime::ReaderRole::Observer, robot));
  // Every status writer discovery shows has its transient-local last sample to give. Done when
  // each has given it and discovery has been quiet for half a second (no newcomer on the way).
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(w.timeout));
  auto writers = [&] {
    std::size_t n = 0;
    for (const auto& e : w.participant->discovery().endpoints())
      for (const auto& robot : robots) n += e.writer && e.topic == runtime::topic_name(robot, suffix);
    return n;
  };
  std::uint64_t generation = w.participant->discovery().generation();
  Clock::time_point quiet_since = Clock::now();
  wait_until(
      mutex, cv,
      [&] {
        const std::uint64_t now = w.participant->discovery().generation();
        if (now != generation) generation = now, quiet_since = Clock::now();
        return !last.empty() && last.size() >= writers() &&
               Clock::now() - quiet_since >= std::chrono::milliseconds(500);
      },
      deadline);
  readers.clear();
  std::lock_guard<std::mutex> lock(mutex);
  if (last.empty()) throw NothingFound{"status: component_status has writers but none sent its status in time"};
  std::printf("%-12s %-22s %-9s %10s %10s %8s %8s %8s %7s  %s\n", "ROBOT", "COMPONENT", "STATE", "IN", "OUT", "DROPPED",
              "WARNINGS", "DEV_ERR", "AGE_S", "LAST_ERROR");
  const std::int64_t now = runtime::system_now_ns();
  for (const auto& [key, s] : last)
    std::printf("%-12s %-22s %-9s %10" PRIu64 " %10" PRIu64 " %8" PRIu64 " %8" PRIu64 " %8" PRIu64 " %7.1f  %s\n",
                key.first.c_str(), key.second.c_str(), runtime::component_state_name(s.state()), s.samples_in(),
                s.samples_out(), s.samples_dropped(), s.warnings(), s.device_errors(),
                (static_cast<double>(now) - static_cast<double>(s.stamp_ns())) * 1e-9,
                s.last_error().size() == 0 ? "-" : s.last_error().c_str());
  return 0;
}

int topics(const std::vector<std::string>& args) {
  Common c;
  c.timeout = "2";
  const std::string text = usage(kTopicsUsage);
  Options o("topics", text.c_str(), args);
  if (!declare(o, c).parse()) return 0;
  catch_interrupts();
  Watch w = open_watch("topics", c);
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(w.timeout));
  while (!interrupted.load() && Clock::now() < deadline) w.participant->discovery().wait_for_change(deadline);
  struct Row {
    std::set<std::string> types;
    std::vector<std::string> writers, readers;
  };
  std::map<std::string, Row> rows;
  const std::string prefix = w.robot.empty() ? "" : "facetrack/" + w.robot + "/";
  for (const auto& e : w.participant->discovery().endpoints()) {
    if (!prefix.empty() && e.topic.rfind(prefix, 0) != 0) continue;
    Row& r = rows[e.topic];
    r.types.insert(e.type);
    (e.writer ? r.writers : r.readers).push_back(e.owner.describe());
  }
  if (rows.empty()) {
    std::ostringstream why;
    why << "topics: no " << (w.robot.empty() ? "" : "facetrack/" + w.robot + "/ ") << "topics on domain "
        << w.dds.domain << " within " << w.timeout << " s";
    throw NothingFound{why.str()};
  }
  for (auto& [topic, r] : rows) {
    std::string types;
    for (const auto& t : r.types) types += (types.empty() ? "" : " | ") + t;
    std::printf("%s  %s\n", topic.c_str(), types.c_str());
    std::sort(r.writers.begin(), r.writers.end());
    std::sort(r.readers.begin(), r.readers.end());
    for (const auto& who : r.writers) std::printf("  writer  %s\n", who.c_str());
    for (const auto& who : r.readers) std::printf("  reader  %s\n", who.c_str());
  }
  return 0;
}

// Runs a tool: nothing found is one line and exit 1; bad input is a UsageError (exit 2).
int guarded(int (*tool)(const std::vector<std::string>&), const std::vector<std::string>& args) {
  try {
    return tool(args);
  } catch (const NothingFound& e) {
    std::cerr << "facetrack: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace

void catch_interrupts() {
  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool interrupt_requested() { return interrupted.load(); }

std::string default_profile_file() {
  const char* env = std::getenv("FACETRACK_PROFILE");
  return env != nullptr && *env != '\0' ? env : FACETRACK_DEFAULT_PROFILE;
}

int echo_main(const std::vector<std::string>& args) { return guarded(echo, args); }
int hz_main(const std::vector<std::string>& args) { return guarded(hz, args); }
int status_main(const std::vector<std::string>& args) { return guarded(status, args); }
int topics_main(const std::vector<std::string>& args) { return guarded(topics, args); }

}  // namespace facetrack::app

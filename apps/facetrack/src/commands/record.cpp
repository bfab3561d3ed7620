// facetrack record and facetrack replay: every topic of a robot to an MCAP file (mcap.h), and back
// onto a domain. The schemas are the IDL text (omgidl), the messages the CDR bytes as on the wire,
// so Foxglove's libraries open the file as it is.
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "facetrack/app/cdr.h"
#include "facetrack/app/cli.h"
#include "facetrack/app/deployment.h"
#include "facetrack/app/keystore.h"
#include "facetrack/app/mcap.h"
#include "facetrack/app/tools.h"
#include "facetrack/runtime/component.h"
#include "facetrack/runtime/dds.h"
#include "facetrack/runtime/topics.h"

extern const char* const kFacetrackIdl;

namespace facetrack::app {

namespace {

using Clock = std::chrono::steady_clock;

const char* kRecordUsage =
    "usage: facetrack record CONFIG -o FILE [--force] [--duration S] [--compression C]\n"
    "                               [--split-size MB] [--split-duration S] [--set KEY=VALUE]...\n"
    "\n"
    "Records every topic of CONFIG's robot, on its domain and profile, into an MCAP file: one\n"
    "channel per topic, the omgidl schema (idl/facetrack.idl) per type, and each sample's CDR\n"
    "bytes as on the wire with its receive (log) and source (publish) times, in compressed\n"
    "chunks (one a second) with message indexes and a summary (statistics, chunk indexes), so a\n"
    "reader seeks in it by time (Foxglove). Stops at SIGINT or SIGTERM, or after --duration, and\n"
    "finishes the file cleanly. Start it before a lockstep run: it reads as the components do,\n"
    "so it gets every sample.\n"
    "\n"
    "options:\n"
    "  -o FILE             the MCAP file to write (a file there is refused unless --force); split,\n"
    "                      FILE_0.mcap, FILE_1.mcap, ... (FILE without its .mcap)\n"
    "  --force             replace FILE\n"
    "  --duration S        stop after S seconds\n"
    "  --compression C     of each chunk: zstd (default), lz4 or none\n"
    "  --split-size MB     start a new file once this one holds MB megabytes\n"
    "  --split-duration S  start a new file once this one spans S seconds of messages\n"
    "  --set KEY=VALUE     override a config value (VALUE is YAML)\n"
    "  --keystore DIR      a secure deployment's keystore, for its tools identity (default: with\n"
    "                      dds.secure on, CONFIG's dds.keystore)\n"
    "  -h, --help          show this text\n";

// A positive number of `unit` for `option`, or UsageError naming it.
double positive_of(const std::string& option, const std::string& text, const char* unit) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || !(v > 0) || !std::isfinite(v))
    throw UsageError{option + ": must be a number of " + unit + " above 0, got '" + text + "'"};
  return v;
}

int record(const std::vector<std::string>& args) {
  std::string config, out, duration_text, keystore, compression = "zstd", split_size_text, split_duration_text;
  std::vector<std::string> overrides;
  bool force = false;
  if (!Options("record", kRecordUsage, args)
           .positional("CONFIG", config)
           .value("-o", out)
           .flag("--force", force)
           .value("--duration", duration_text)
           .value("--compression", compression)
           .value("--split-size", split_size_text)
           .value("--split-duration", split_duration_text)
           .value("--keystore", keystore)
           .repeated("--set", overrides)
           .parse())
    return 0;
  if (out.empty()) throw UsageError{"record: -o FILE is required (see facetrack record --help)"};
  mcap::WriterOptions options;
  options.chunked = true;
  options.compression = compression == "none" ? "" : compression;
  if (compression.empty() || !mcap::known_compression(options.compression))
    throw UsageError{"--compression: must be zstd, lz4 or none, got '" + compression + "'"};
  const double split_size = split_size_text.empty() ? 0.0 : positive_of("--split-size", split_size_text, "megabytes");
  const double split_duration =
      split_duration_text.empty() ? 0.0 : positive_of("--split-duration", split_duration_text, "seconds");
  const bool split = split_size > 0 || split_duration > 0;
  // Split: FILE_0.mcap, FILE_1.mcap, ... as ros2 bag record names its files.
  const std::string stem =
      out.size() > 5 && out.substr(out.size() - 5) == ".mcap" ? out.substr(0, out.size() - 5) : out;
  const auto file_name = [&](int k) { return split ? stem + "_" + std::to_string(k) + ".mcap" : out; };
  {
    // An earlier recording is never lost to a new one by accident; a device (/dev/null) is no file.
    std::error_code ec;
    const std::string first = file_name(0);
    const auto status = std::filesystem::status(first, ec);
    if (std::filesystem::is_directory(status)) throw UsageError{"-o " + first + ": is a folder"};
    if (std::filesystem::is_regular_file(status) && !force)
      throw UsageError{"-o " + first + ": the file exists (an earlier recording?); give --force to replace it"};
    // A split recording's later parts too: none of an earlier one is overwritten, nor left beside
    // a new one as if it belonged to it.
    if (split && !force && std::filesystem::exists(file_name(1), ec))
      throw UsageError{"-o " + file_name(1) + ": the file exists (an earlier recording?); give --force to replace it"};
  }
  const double duration = duration_text.empty() ? 0.0 : positive_of("--duration", duration_text, "seconds");
  auto joined = join_deployment(config, overrides, keystore, kToolsIdentity);
  if (!joined) return 2;
  const Deployment& d = joined->deployment;
  runtime::RunContext& ctx = joined->ctx;
  catch_interrupts();
  std::unique_ptr<mcap::Writer> file;
  std::vector<std::string> written;  // the files, in order
  // A file with its schemas and channels first: one that cannot take them (a full disk,
  // /dev/full) is refused before anything is read.
  const auto open = [&](int k) {
    file = std::make_unique<mcap::Writer>(file_name(k), "facetrack record", options);
    written.push_back(file_name(k));
    std::uint16_t id = 0;
    runtime::for_each_topic([&](const auto& sample) {
      using T = runtime::Topic<std::decay_t<decltype(sample)>>;
      ++id;
      typename T::PubSubType type;
      file->schema({id, type.getName(), "omgidl", kFacetrackIdl});
      file->channel({id,
                     id,
                     runtime::topic_name(d.robot, T::spec.suffix),
                     "cdr",
                     {{"qos_kind", runtime::topic_kind_name(T::spec.kind)}}});
    });
    file->flush();
  };
  try {
    open(0);
  } catch (const mcap::Error& e) {
    std::cerr << "facetrack: " << e.what() << "\n";
    return 2;
  }
  ctx.dds.announcement_period = 0.25;
  // Every sample by copy, over UDP: a reader of a writer's data-sharing pool (Fast DDS's shared
  // memory between processes of a host) loses what it has not yet taken when that writer is
  // deleted, which a composed lockstep run does a moment after its last frame (seen: 85 of 90
  // face observations on a loaded host). A copy is the recorder's once it is acknowledged.
  ctx.dds.shared_memory = false;
  runtime::Participant participant(ctx.dds, "record", ctx.lockstep());
  // Lockstep topics are transient-local: reading as the components do gets every sample, even
  // those written before this reader matched. Real-time ones are read with the least any
  // writer offers.
  const auto role = ctx.lockstep() ? runtime::ReaderRole::Component : runtime::ReaderRole::Observer;

  std::mutex mutex;
  std::map<std::string, std::uint64_t> counts;
  std::uint32_t sequence = 0;
  std::string failure;
  std::vector<std::shared_ptr<void>> readers;
  std::uint16_t id = 0;
  runtime::for_each_topic([&](const auto& sample) {
    using Msg = std::decay_t<decltype(sample)>;
    using T = runtime::Topic<Msg>;
    ++id;
    const std::string topic = runtime::topic_name(d.robot, T::spec.suffix);
    const std::uint16_t channel = id;
    auto reader = std::make_shared<runtime::Reader<Msg>>(
        participant,
        typename runtime::Reader<Msg>::TimedCallback([&, channel, topic](const Msg& s, std::int64_t source_ns) {
          mcap::Message m;
          m.channel_id = channel;
          m.publish_time = static_cast<std::uint64_t>(source_ns);
          m.data = serialized(s);
          std::lock_guard<std::mutex> lock(mutex);
          m.log_time = static_cast<std::uint64_t>(runtime::system_now_ns());  // in file order
          if (!failure.empty() || !file) return;
          m.sequence = sequence++;
          try {
            file->message(m);
            ++counts[topic];
            if ((split_size > 0 && static_cast<double>(file->size()) >= split_size * 1e6) ||
                (split_duration > 0 &&
                 static_cast<double>(file->last_time() - file->first_time()) * 1e-9 >= split_duration)) {
              file->finish();
              open(static_cast<int>(written.size()));
            }
          } catch (const mcap::Error& e) {
            failure = e.what();
          }
        }),
        role);
    readers.push_back(reader);
  });
  std::cout << "record: " << out << ": recording " << runtime::topic_table().size() << " topics of robot " << d.robot
            << " on domain " << d.domain << "\n"
            << std::flush;
  const auto until =
      duration > 0 ? Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(duration))
                   : Clock::time_point::max();
  // A signal has no event to wait on here: the flag is looked at ten times a second.
  auto next_flush = Clock::now() + std::chrono::seconds(1);
  while (!interrupt_requested() && Clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    std::lock_guard<std::mutex> lock(mutex);
    // Once a second to the disk: a write that fails is reported within a second, not at the end.
    if (failure.empty() && Clock::now() >= next_flush) {
      next_flush = Clock::now() + std::chrono::seconds(1);
      try {
        file->flush();
      } catch (const mcap::Error& e) {
        failure = e.what();
      }
    }
    if (!failure.empty()) break;
  }
  readers.clear();
  std::lock_guard<std::mutex> lock(mutex);
  try {
    file->finish();
  } catch (const mcap::Error& e) {
    if (failure.empty()) failure = e.what();
  }
  file.reset();
  if (!failure.empty()) {
    std::cerr << "facetrack: " << failure << "; the recording is incomplete\n";
    return kExitDataLost;
  }
  std::uint64_t total = 0;
  for (const auto& [t, n] : counts) total += n;
  std::cout << "record: " << total << " messages on " << counts.size() << " topics in " << out;
  if (split) {
    std::cout << ", split into " << written.size() << " files:";
    for (const auto& w : written) std::cout << " " << w;
  }
  std::cout << "\n";
  return 0;
}

const char* kReplayUsage =
    "usage: facetrack replay FILE [--domain N] [--profile FILE] [--robot NAME] [--topics A,B]\n"
    "                             [--rate X | --fast] [--lockstep [--answers A,B]] [--timeout S]\n"
    "\n"
    "Publishes an MCAP file that facetrack record wrote, at the recorded pace (--rate 2: twice as\n"
    "fast; --fast: as fast as the readers take it), on the recorded robot's topics or --robot's,\n"
    "only --topics' if given (suffixes, e.g. face_observation,robot_state). The whole file is\n"
    "checked first: a file that is not MCAP, truncated, from another tool, or with a message that\n"
    "does not decode as its topic's type is refused at its first bad record, and nothing is\n"
    "published. --lockstep replays into a lockstep deployment: its QoS (transient-local, reliable),\n"
    "frame by frame in seq order, each frame once the stages downstream have answered the last one\n"
    "on each --answers topic (default: tracking_command,wheel_command, less those replayed); no\n"
    "answer in 10 s: exit 1.\n"
    "\n"
    "options:\n"
    "  --domain N          the DDS domain id, 0..232 (default 0)\n"
    "  --profile FILE      the Fast DDS XML profiles file (default: config/fastdds_loopback.xml)\n"
    "  --robot NAME        publish as this robot (default: the recorded one)\n"
    "  --topics A,B        only these topics\n"
    "  --rate X            X times the recorded pace, 0.001 to 1000 (default 1)\n"
    "  --fast              no pacing: each sample once the last is acknowledged\n"
    "  --lockstep          into a lockstep deployment, paced by its answers\n"
    "  --answers A,B       the topics that answer each frame (lockstep; 'none': each sample once\n"
    "                      the readers have acknowledged the last)\n"
    "  --timeout S         how long to wait for a reader of each topic (default 20); none: exit 1\n"
    "  -h, --help          show this text\n";

// One message ready to publish.
struct Prepared {
  std::uint64_t log_time;
  // Writes, and waits for the acknowledgements with --fast or when `behind` the recorded pace:
  // a writer never outruns its reliable readers, whose missed samples it could not tell.
  std::function<void(bool behind)> publish;
  std::optional<std::uint32_t> seq;  // the frame it belongs to; none: a status
  bool observation = false;          // a face_observation, which a controller answers
};

template <class Msg, class = void>
struct HasSeq : std::false_type {};
template <class Msg>
struct HasSeq<Msg, std::void_t<decltype(std::declval<const Msg&>().seq())>> : std::true_type {};

// The answers of the stages downstream, for lockstep pacing: per topic, the newest frame answered.
class Answers {
 public:
  explicit Answers(std::size_t topics) : newest_(topics, -1) {}
  void on(std::size_t topic, std::uint32_t seq) {
    std::lock_guard<std::mutex> lock(mutex_);
    newest_[topic] = std::max<std::int64_t>(newest_[topic], seq);
    changed_.notify_all();
  }
  // The first topic that has not answered `seq` within `timeout`; npos: all have (or interrupted).
  std::size_t wait_for(std::uint32_t seq, std::chrono::steady_clock::duration timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    auto missing = [&] {
      for (std::size_t i = 0; i < newest_.size(); ++i)
        if (newest_[i] < static_cast<std::int64_t>(seq)) return i;
      return std::string::npos;
    };
    // In slices: a signal sets a flag and notifies nobody.
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (missing() != std::string::npos && !interrupt_requested() && std::chrono::steady_clock::now() < until)
      changed_.wait_for(lock, std::min<std::chrono::steady_clock::duration>(std::chrono::milliseconds(100),
                                                                            until - std::chrono::steady_clock::now()));
    return interrupt_requested() ? std::string::npos : missing();
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<std::int64_t> newest_;
};

constexpr double kMinRate = 1e-3, kMaxRate = 1e3;

int replay(const std::vector<std::string>& args) {
  std::string path, domain_text = "0", profile, robot_arg, topics_arg, answers_arg, timeout_text = "20";
  std::optional<std::string> rate_given;
  bool fast = false, lockstep = false;
  if (!Options("replay", kReplayUsage, args)
           .positional("FILE", path)
           .value("--domain", domain_text)
           .value("--profile", profile)
           .value("--robot", robot_arg)
           .value("--topics", topics_arg)
           .value("--rate", rate_given)
           .flag("--fast", fast)
           .flag("--lockstep", lockstep)
           .value("--answers", answers_arg)
           .value("--timeout", timeout_text)
           .parse())
    return 0;
  const double reader_wait_s = seconds_of("--timeout", timeout_text, 0.01, 3600.0);
  const auto reader_wait = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(reader_wait_s));
  const std::string rate_text = rate_given.value_or("1");
  char* end = nullptr;
  const double rate = std::strtod(rate_text.c_str(), &end);
  if (end == rate_text.c_str() || *end != '\0' || !(rate >= kMinRate && rate <= kMaxRate))
    throw UsageError{"--rate: must be a number from 0.001 to 1000, got '" + rate_text + "'"};
  if (fast && rate_given) throw UsageError{"--rate and --fast: give one (--fast does not pace)"};
  std::set<std::string> only;
  if (!topics_arg.empty()) {
    for (const std::string& t : split_list("--topics", topics_arg)) {
      bool known = false;
      for (const auto& row : runtime::topic_table()) known = known || row.suffix == t;
      if (!known) throw UsageError{"--topics: unknown topic '" + t + "'"};
      only.insert(t);
    }
  }
  const std::string kTracking = runtime::Topic<msg::TrackingCommand>::spec.suffix;
  const std::string kWheel = runtime::Topic<msg::WheelCommand>::spec.suffix;
  if (!answers_arg.empty() && !lockstep) throw UsageError{"--answers: only with --lockstep"};
  std::vector<std::string> answer_topics;
  if (!answers_arg.empty() && answers_arg != "none") {
    for (const std::string& t : split_list("--answers", answers_arg)) {
      if (t != kTracking && t != kWheel)
        throw UsageError{"--answers: must be tracking_command, wheel_command or both, got '" + t + "'"};
      answer_topics.push_back(t);
    }
  }
  mcap::Contents contents;
  try {
    contents = mcap::read(path);
  } catch (const mcap::Error& e) {
    std::cerr << "facetrack: " << e.what() << "\n";
    return 2;
  }
  // Each channel: a facetrack topic, its omgidl schema and CDR; one robot in the file.
  std::map<std::uint16_t, std::string> suffix_of;
  std::string recorded_robot;
  for (const auto& ch : contents.channels) {
    const std::string where = path + ": channel " + std::to_string(ch.id) + " (" + ch.topic + "): ";
    const auto slash = ch.topic.find('/', 10);
    if (ch.topic.rfind("facetrack/", 0) != 0 || slash == std::string::npos) {
      std::cerr << "facetrack: " << where << "not a facetrack topic (facetrack/<robot>/<topic>)\n";
      return 2;
    }
    const std::string suffix = ch.topic.substr(slash + 1);
    const runtime::TopicInfo* info = nullptr;
    for (const auto& row : runtime::topic_table())
      if (row.suffix == suffix) info = &row;
    const mcap::Schema* schema = contents.schema(ch.schema_id);
    if (info == nullptr || ch.message_encoding != "cdr" || schema == nullptr || schema->encoding != "omgidl" ||
        schema->name != info->type) {
      std::cerr << "facetrack: " << where << "not a topic facetrack record writes (a facetrack topic, cdr, and the "
                << "omgidl schema of its type)\n";
      return 2;
    }
    recorded_robot = ch.topic.substr(10, slash - 10);
    suffix_of[ch.id] = suffix;
  }
  const std::string robot = robot_arg.empty() ? recorded_robot : robot_arg;
  if (!runtime::valid_robot_name(robot))
    throw UsageError{"--robot: must be 1 to 32 letters, digits or '_', got '" + robot + "'"};

  int domain = -1;
  try {
    std::size_t used = 0;
    domain = std::stoi(domain_text, &used);
    if (used != domain_text.size()) domain = -1;
  } catch (...) {
  }
  if (domain < 0 || domain > 232)
    throw UsageError{"--domain: must be an integer from 0 to 232, got '" + domain_text + "'"};
  runtime::DdsSettings dds;
  dds.domain = domain;
  dds.profile_file = profile.empty() ? default_profile_file() : profile;
  dds.robot = robot;
  dds.announcement_period = 0.25;  // readers that start after the replay learn of it quickly
  if (const std::string bad = runtime::profile_file_error(dds.profile_file); !bad.empty())
    throw UsageError{"--profile " + bad};
  // Every message decodes before anything joins the domain: a bad file publishes nothing.
  struct Route {
    std::function<bool(const std::string&, Prepared&)> prepare;
    std::function<void(runtime::Participant&)> open;  // its writer, once the file is good
    std::function<void()> close;
    std::function<bool()> has_reader;
    std::function<bool(std::chrono::milliseconds)> acknowledged;
  };
  std::map<std::string, Route> routes;
  runtime::for_each_topic([&](const auto& sample) {
    using Msg = std::decay_t<decltype(sample)>;
    const std::string suffix = runtime::Topic<Msg>::spec.suffix;
    if (!only.empty() && !only.count(suffix)) return;
    auto slot = std::make_shared<std::unique_ptr<runtime::Writer<Msg>>>();
    Route r;
    // `fast` by reference: lockstep decides it once the file's topics are known.
    r.prepare = [slot, &fast, suffix](const std::string& bytes, Prepared& p) {
      auto msg = std::make_shared<Msg>();
      if (!deserialized(bytes, *msg)) return false;
      if constexpr (HasSeq<Msg>::value) p.seq = msg->seq();
      p.observation = suffix == runtime::Topic<msg::FaceObservation>::spec.suffix;
      p.publish = [slot, msg, &fast](bool behind) {
        (*slot)->write(*msg);
        if (fast || behind) (*slot)->wait_acknowledged(std::chrono::milliseconds(1000));
      };
      return true;
    };
    r.open = [slot](runtime::Participant& participant) { *slot = std::make_unique<runtime::Writer<Msg>>(participant); };
    r.close = [slot] { slot->reset(); };
    r.has_reader = [slot] { return (*slot)->wait_for_readers(1, std::chrono::milliseconds(0)); };
    r.acknowledged = [slot](std::chrono::milliseconds timeout) { return (*slot)->wait_acknowledged(timeout); };
    routes[suffix] = std::move(r);
  });
  std::vector<Prepared> queue;
  std::set<std::string> used;
  for (std::size_t i = 0; i < contents.messages.size(); ++i) {
    const auto& m = contents.messages[i];
    const std::string& suffix = suffix_of[m.channel_id];
    if (!routes.count(suffix)) continue;
    Prepared p{m.log_time, {}, {}, false};
    if (!routes[suffix].prepare(m.data, p)) {
      std::cerr << "facetrack: " << path << ": message " << i + 1 << " (sequence " << m.sequence << ", on " << suffix
                << "): its " << m.data.size() << " bytes are not one CDR-encoded "
                << contents.schema(contents.channel(m.channel_id)->schema_id)->name << "; nothing was published\n";
      return 2;
    }
    used.insert(suffix);
    queue.push_back(std::move(p));
  }
  if (queue.empty()) {
    // Waiting for readers of nothing would end in an exit 0 that published nothing.
    std::cerr << "facetrack: replay: " << path << " holds no message"
              << (topics_arg.empty() ? std::string() : " of " + topics_arg) << "; nothing was published\n";
    return 2;
  }
  // Lockstep: frame by frame, in seq order (file order within a frame; a status goes with the
  // message before it), whatever order the recorder received them in.
  if (lockstep && answers_arg.empty())
    for (const auto& t : {kTracking, kWheel})
      if (!used.count(t)) answer_topics.push_back(t);
  for (const auto& t : answer_topics)
    if (used.count(t)) throw UsageError{"--answers: " + t + " is replayed, so it cannot answer"};
  const bool observations = used.count(runtime::Topic<msg::FaceObservation>::spec.suffix) > 0;
  if (!answer_topics.empty() && !answers_arg.empty() && !observations)
    throw UsageError{"--answers: nothing to answer: no face_observation is replayed"};
  const bool paced_by_answers = lockstep && !answer_topics.empty() && observations;
  // Lockstep without answers: frames in seq order, each sample once the readers have it (the
  // recorded times are out of order once sorted by frame).
  if (lockstep && !paced_by_answers) fast = true;
  if (lockstep) {
    std::uint32_t frame = 0;
    for (auto& p : queue) {
      if (p.seq) frame = *p.seq;
      p.seq = frame;
    }
    std::stable_sort(queue.begin(), queue.end(), [](const Prepared& a, const Prepared& b) { return *a.seq < *b.seq; });
  }
  catch_interrupts();
  dds.lockstep_history = static_cast<std::uint32_t>(std::min<std::size_t>(queue.size(), UINT32_MAX));
  runtime::Participant participant(dds, "replay", lockstep);
  for (const auto& s : used) routes[s].open(participant);
  // Every writer goes before the participant, however replay ends (each waits for its readers to
  // acknowledge what is in flight).
  struct CloseRoutes {
    std::map<std::string, Route>& routes;
    ~CloseRoutes() {
      for (auto& [suffix, r] : routes) r.close();
    }
  } close_routes{routes};
  Answers answers(answer_topics.size());
  std::unique_ptr<runtime::Reader<msg::TrackingCommand>> tracking_answers;
  std::unique_ptr<runtime::Reader<msg::WheelCommand>> wheel_answers;
  for (std::size_t i = 0; paced_by_answers && i < answer_topics.size(); ++i) {
    if (answer_topics[i] == kTracking)
      tracking_answers = std::make_unique<runtime::Reader<msg::TrackingCommand>>(
          participant, [&answers, i](const msg::TrackingCommand& c) { answers.on(i, c.seq()); });
    else
      wheel_answers = std::make_unique<runtime::Reader<msg::WheelCommand>>(
          participant, [&answers, i](const msg::WheelCommand& c) { answers.on(i, c.seq()); });
  }
  constexpr auto kAnswerTimeout = std::chrono::seconds(10);
  std::optional<std::uint32_t> asked;  // the last frame whose observation went out, unanswered
  auto answered = [&]() {
    if (!asked) return true;
    const std::size_t missing = answers.wait_for(*asked, kAnswerTimeout);
    if (missing == std::string::npos) return true;
    std::cerr << "facetrack: replay: no " << answer_topics[missing] << " answered face_observation seq " << *asked
              << " within " << std::chrono::duration_cast<std::chrono::seconds>(kAnswerTimeout).count()
              << " s (is a lockstep deployment reading robot " << robot << " on domain " << domain
              << "? --answers names the topics that answer); stopping\n";
    return false;
  };
  // Every topic has a reader before the first sample goes: real-time readers get nothing that was
  // written before they matched. One deadline for all of them, and a signal ends the wait.
  {
    std::cout << "replay: waiting up to " << timeout_text << " s for a reader of each topic\n" << std::flush;
    const auto until = Clock::now() + reader_wait;
    std::string missing;
    while (!interrupt_requested()) {
      missing.clear();
      for (const auto& s : used)
        if (!routes[s].has_reader()) missing += (missing.empty() ? "" : ", ") + s;
      if (missing.empty() || Clock::now() >= until) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));  // discovery has no event to wait on here
    }
    if (interrupt_requested()) {
      std::cerr << "facetrack: replay: interrupted before anything was published\n";
      return 1;
    }
    if (!missing.empty()) {
      std::cerr << "facetrack: replay: no reader of " << missing << " (robot " << robot << ", domain " << domain
                << ") within " << timeout_text << " s (--timeout); nothing was published\n";
      return 1;
    }
  }
  std::cout << "replay: " << queue.size() << " messages on " << used.size() << " topics as robot " << robot
            << " on domain " << domain << "\n"
            << std::flush;
  const auto t0 = Clock::now();
  const std::uint64_t first = queue.empty() ? 0 : queue.front().log_time;
  std::size_t sent = 0;
  bool stalled = false;
  for (const auto& p : queue) {
    if (interrupt_requested()) break;
    bool behind = false;
    if (paced_by_answers) {
      if (asked && *p.seq != *asked) {  // a new frame: once the last one is answered
        stalled = !answered();
        if (stalled || interrupt_requested()) break;
        asked.reset();
      }
      if (p.observation) asked = *p.seq;
    } else if (!fast) {
      const double at = static_cast<double>(p.log_time - first) * 1e-9 / rate;
      const auto when = t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(at));
      // In slices, so a signal is heard however slow the rate.
      while (!interrupt_requested() && Clock::now() < when)
        std::this_thread::sleep_until(std::min(when, Clock::now() + std::chrono::milliseconds(100)));
      if (interrupt_requested()) break;
      behind = Clock::now() > when + std::chrono::milliseconds(1);
    }
    p.publish(behind);
    ++sent;
  }
  // Real time: what the reliable readers have not acknowledged was not delivered. (Lockstep's
  // answers prove delivery, and its stages leave after the last frame.)
  bool delivered = true;
  if (!lockstep && !interrupt_requested())
    for (const auto& s : used)
      delivered = !interrupt_requested() && routes[s].acknowledged(std::chrono::milliseconds(2000)) && delivered;
  if (!stalled && paced_by_answers) stalled = !answered();  // the last frame's answer too
  std::cout << "replay: published " << sent << " of " << queue.size() << " messages\n" << std::flush;
  if (!delivered) {
    std::cerr << "facetrack: replay: a reader did not acknowledge every sample within 2 s (it may have missed some: "
                 "try a lower --rate, or --fast)\n";
    return 1;
  }
  if (sent == 0 && !queue.empty()) return 1;
  return stalled || interrupt_requested() ? 1 : 0;
}

}  // namespace

int record_main(const std::vector<std::string>& args) { return record(args); }
int replay_main(const std::vector<std::string>& args) { return replay(args); }

}  // namespace facetrack::app

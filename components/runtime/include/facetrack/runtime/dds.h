// The DDS side every component shares: one DomainParticipant per component from the deployment's
// XML profile, typed writers and readers, and the QoS of each kind of topic (docs/topics.md).
//
// Components only touch DDS through this header; their cores never see it.
#pragma once

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <chrono>
#include <condition_variable>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>

#include <fastdds/rtps/common/InstanceHandle.h>

#include <algorithm>
#include <atomic>
#include <set>
#include <vector>

#include "facetrack/runtime/discovery.h"
#include "facetrack/runtime/topics.h"

namespace facetrack::runtime {

struct DdsSettings {
  int domain = 0;
  std::string profile_file;                // absolute path of the Fast DDS XML profiles file
  std::string profile_name = "facetrack";  // participant profile inside it
  std::string robot;
  // false: leave the profile's shared-memory transports out and talk UDP only. A process that
  // replaces a killed one takes its participant id and so its SHM port, and Fast DDS 2.9 then
  // takes seconds to deliver to it through that port again (measured: 2.5 s, against 40 ms
  // over UDP).
  bool shared_memory = true;
  // Real time, command topics: the longest gap between two samples before both ends report a
  // missed deadline, and the lease within which a writer's participant must show it is alive.
  double command_deadline = 0.5;  // s
  double liveliness_lease = 1.0;  // s
  // IPv4 addresses the profile's UDPv4 transports are limited to (their interfaceWhiteList);
  // empty: as the profile says.
  std::vector<std::string> interfaces;
  // s between this participant's discovery announcements; 0: the profile's (Fast DDS: 3 s). A
  // tool that joins a running deployment announces itself often: a participant that started
  // after it learns of it only from an announcement, and a lockstep run may be over in 2 s.
  double announcement_period = 0.0;
  // Lockstep: samples each writer keeps for a reader that matches late (a recorder, a stage that
  // started after its writer). A run's frames, so a late reader still gets every one; at most
  // kMaxLockstepHistory.
  std::uint32_t lockstep_history = 32;
  static constexpr std::uint32_t kMaxLockstepHistory = 20000;
  // DDS Security (security.h): the keystore folder ("" : none), and whose identity the
  // participant takes ("": the component's name). Checked before any participant is made.
  std::string keystore;
  std::string identity;
};

// What a participant's readers and writers have reported of their QoS contracts, for the
// component's log and ComponentStatus. Written on DDS threads, read by the component's loop.
class QosEvents {
 public:
  // Malformed: a sample whose bytes are not its type's (CheckedType), dropped. Unauthenticated: a
  // participant DDS Security refused at authentication (no certificate, one of another identity
  // CA, or a handshake that never completed): it will exchange nothing with this one. Fast DDS
  // 2.9 reports a refused grant (valid identity, foreign permissions) only in its own log.
  enum Kind { Deadline = 0, Liveliness = 1, Malformed = 2, Unauthenticated = 3 };
  static constexpr int kKinds = 4;
  void deadline_missed(const std::string& what) { note(Deadline, what); }
  void liveliness_lost(const std::string& what) { note(Liveliness, what); }
  void malformed_sample(const std::string& what) { note(Malformed, what); }
  void participant_refused(const std::string& what) { note(Unauthenticated, what); }
  // Readers of this participant whose deadline passed and that have received nothing since. A
  // writer that goes quiet while its input is quiet is not reported: the reader said why.
  void input_late(bool late) { late ? ++late_inputs_ : --late_inputs_; }
  bool any_input_late() const { return late_inputs_.load() > 0; }
  std::uint64_t count(Kind k) const { return counts_[k].load(); }
  std::string last(Kind k) const {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_[k];
  }

 private:
  void note(Kind k, const std::string& what) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      last_[k] = what;
    }
    ++counts_[k];
  }
  std::atomic<std::uint64_t> counts_[kKinds] = {};
  std::atomic<int> late_inputs_{0};
  mutable std::mutex mutex_;
  std::string last_[kKinds];
};

// "facetrack.<robot>.<component>": every facetrack participant's name.
inline std::string participant_name(const std::string& robot, const std::string& component) {
  return "facetrack." + robot + "." + component;
}

// "0.5 s".
std::string deadline_text(double seconds);

// What is wrong with a Fast DDS XML profiles file, as "<file>: <why>" (a missing file, or the
// XML parser's error and line), or "" when it parses. Fast DDS may still refuse what it means.
std::string profile_file_error(const std::string& file);

// The discovery server a profile's participants are clients of (its first RemoteServer), as
// `fastdds discovery` takes it: -i id (byte 2 of the prefix, 44.53.<id>.5f.45.50.52.4f.53.49.4d.41),
// -l address and -p port.
struct DiscoveryServer {
  int id = 0;
  std::string address;
  int port = 11811;
};
// Nothing when the profile names no server. Throws DdsError for a RemoteServer that
// `fastdds discovery` could not be (another prefix form, no UDPv4 locator).
std::optional<DiscoveryServer> discovery_server_of(const std::string& profile_file);

class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A topic type that says when a sample's bytes are not its type's. fastddsgen's deserialize()
// throws on a bad encapsulation header (fuzzing found it) and returns false on a short sample,
// and Fast DDS 2.9's take ignores what it returns. Fast DDS dropped such samples before any take
// in our tests (DriverRefuses.BytesThatAreNotAWheelCommandAndLivesOn), but nothing promises it:
// one that reached a take would hand the reader half a sample, or end the process. This catches
// both and marks the sample, on the taking thread, for the Reader to drop and count (refused()).
// Serialising is the generated code's.
template <class PubSub>
class CheckedType : public PubSub {
 public:
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    bool ok = false;
    try {
      ok = PubSub::deserialize(payload, data);
    } catch (...) {
      ok = false;
    }
    if (!ok) refused() = true;
    return ok;
  }
  // Set by a deserialize() on this thread that failed; the reader clears it.
  static bool& refused() {
    static thread_local bool flag = false;
    return flag;
  }
};

// What a reader asks of its writers (dds.cpp).
enum class ReaderRole {
  Component,  // the topic's QoS: on a command topic in real time, a deadline and a lease
  AnyWriter,  // the same without deadline or lease: matches every writer, a stranger's too
  Observer,   // observer_qos: a tool watching any deployment
  // observer_qos, best effort on every topic but Status: a live viewer (the bridge), to which a
  // writer sends each sample once and keeps no acknowledgement state, so watching costs the
  // pipeline as little as it can. A lost sample is replaced by the next one.
  Viewer,
  // A live viewer's reader of a ViewPath::Tap topic: the writers' taps in kViewPartition (view_tap.h),
  // best effort, keep-last 1.
  View,
};

// The DDS partition of the taps that hand a live viewer the pipeline topics (view_tap.h): no
// component's reader and no tool's is in it, so those never match a tap, nor a tap them.
inline constexpr const char* kViewPartition = "facetrack.view";

// Which writer of a topic: the component's own, or its tap for a viewer (kViewPartition).
enum class WriterRole { Component, View };

class Participant {
 public:
  // lockstep: pipeline topics are transient-local (see TopicKind).
  Participant(const DdsSettings& settings, const std::string& component, bool lockstep);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  template <class PubSubType>
  eprosima::fastdds::dds::Topic* topic(const std::string& name) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = topics_.find(name);
    if (it != topics_.end()) return it->second;
    eprosima::fastdds::dds::TypeSupport type(new CheckedType<PubSubType>());
    announce_types(type);
    type.register_type(participant_);
    auto* t = participant_->create_topic(name, type.get_type_name(), eprosima::fastdds::dds::TOPIC_QOS_DEFAULT);
    if (t == nullptr) throw DdsError("cannot create topic " + name);
    topics_[name] = t;
    return t;
  }

  // What each endpoint's discovery data says of its type (docs/topics.md, "What the types announce").
  static void announce_types(eprosima::fastdds::dds::TypeSupport& type);

  eprosima::fastdds::dds::DataWriterQos writer_qos(TopicKind kind) const;
  eprosima::fastdds::dds::DataReaderQos reader_qos(TopicKind kind, ReaderRole role = ReaderRole::Component) const;
  // An observer's reader (the topic tools, record): it matches the writers of any deployment,
  // lockstep or real time, whatever their deadline, and gets each component's last status.
  eprosima::fastdds::dds::DataReaderQos observer_qos(TopicKind kind) const;

  eprosima::fastdds::dds::DomainParticipant* get() { return participant_; }
  const Discovery& discovery() const { return discovery_; }
  QosEvents& qos_events() { return qos_events_; }
  eprosima::fastdds::dds::Publisher* publisher() { return publisher_; }
  eprosima::fastdds::dds::Subscriber* subscriber() { return subscriber_; }
  // The publisher and subscriber in kViewPartition, made on first use.
  eprosima::fastdds::dds::Publisher* view_publisher();
  eprosima::fastdds::dds::Subscriber* view_subscriber();
  // A tap's writer and a viewer's reader of it: best effort, keep-last 1, volatile, no deadline.
  eprosima::fastdds::dds::DataWriterQos view_writer_qos() const;
  const DdsSettings& settings() const { return settings_; }

 private:
  DdsSettings settings_;
  bool lockstep_;
  Discovery discovery_;  // the participant's listener: outlives it
  QosEvents qos_events_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  eprosima::fastdds::dds::Publisher* view_publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* view_subscriber_ = nullptr;
  std::mutex mutex_;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
};

// A writer of Msg's topic for the participant's robot; name, type and QoS come from Topic<Msg>.
template <class Msg>
class Writer : private eprosima::fastdds::dds::DataWriterListener {
 public:
  using Sample = Msg;

  // `robot`: another robot's topic than the participant's (replay).
  explicit Writer(Participant& p, const std::string& robot = "", WriterRole role = WriterRole::Component)
      : participant_(p),
        name_(topic_name(robot.empty() ? p.settings().robot : robot, Topic<Msg>::spec.suffix)),
        publisher_(role == WriterRole::View ? p.view_publisher() : p.publisher()) {
    writer_ = publisher_->create_datawriter(
        p.topic<typename Topic<Msg>::PubSubType>(name_),
        role == WriterRole::View ? p.view_writer_qos() : p.writer_qos(Topic<Msg>::spec.kind), this);
    if (writer_ == nullptr) throw DdsError("cannot create writer for " + name_);
  }
  ~Writer() {
    // A process that ends right after its last write would otherwise take that sample with it:
    // give reliable readers a bounded time to acknowledge what is in flight.
    writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
    writer_->set_listener(nullptr);
    publisher_->delete_datawriter(writer_);
  }

  // Blocks until at least `count` readers are matched, or the timeout; true when they are.
  bool wait_for_readers(int count, std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(match_mutex_);
    return match_cv_.wait_for(lock, timeout, [&] { return matched_ >= count; });
  }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // Blocks until every matched reliable reader has acknowledged what was written, or the timeout.
  bool wait_acknowledged(std::chrono::milliseconds timeout) {
    return writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(
               static_cast<std::int32_t>(timeout.count() / 1000),
               static_cast<std::uint32_t>((timeout.count() % 1000) * 1000000))) == ReturnCode_t::RETCODE_OK;
  }
  bool write(const Sample& s) {
    late_.store(false, std::memory_order_relaxed);
    return writer_->write(const_cast<Sample*>(&s));
  }

 private:
  void on_publication_matched(eprosima::fastdds::dds::DataWriter*,
                              const eprosima::fastdds::dds::PublicationMatchedStatus& st) override {
    {
      std::lock_guard<std::mutex> lock(match_mutex_);
      matched_ = st.current_count;
    }
    match_cv_.notify_all();
  }
  // Fast DDS calls this once per deadline period while nothing is written: one report per spell.
  void on_offered_deadline_missed(eprosima::fastdds::dds::DataWriter*,
                                  const eprosima::fastdds::dds::OfferedDeadlineMissedStatus&) override {
    if (late_.exchange(true) || participant_.qos_events().any_input_late()) return;
    participant_.qos_events().deadline_missed(name_ + ": offered deadline missed: nothing written for " +
                                              deadline_text(participant_.settings().command_deadline));
  }

  Participant& participant_;
  std::string name_;
  eprosima::fastdds::dds::Publisher* publisher_;
  std::atomic<bool> late_{false};  // a deadline missed, and nothing written since
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  std::mutex match_mutex_;
  std::condition_variable match_cv_;
  int matched_ = 0;
};

// A writer of a reader's topic, as the driver's one-writer rule weighs it.
struct WriterSeen {
  PeerWriter who;
  std::chrono::steady_clock::time_point matched;  // when it matched
  std::chrono::steady_clock::time_point last;     // its newest sample (decoded or not), or `matched`
};

// Calls `on_sample` on the DDS listener thread for every valid sample. The callback must be quick:
// components push into a GuardedQueue and return.
template <class Msg>
class Reader : private eprosima::fastdds::dds::DataReaderListener {
 public:
  using Sample = Msg;

  using Callback = std::function<void(const Sample&)>;
  // Also given when the writer wrote the sample (its source timestamp: ns, on the writer's clock).
  using TimedCallback = std::function<void(const Sample&, std::int64_t source_ns)>;

  // `role`: what it asks of writers; `robot`: another robot's topic than the participant's.
  Reader(Participant& p, Callback on_sample, ReaderRole role = ReaderRole::Component, const std::string& robot = "")
      : Reader(p, TimedCallback([f = std::move(on_sample)](const Sample& s, std::int64_t) { f(s); }), role, robot) {}
  Reader(Participant& p, TimedCallback on_sample, ReaderRole role = ReaderRole::Component,
         const std::string& robot = "")
      : participant_(p),
        on_sample_(std::move(on_sample)),
        name_(topic_name(robot.empty() ? p.settings().robot : robot, Topic<Msg>::spec.suffix)),
        subscriber_(role == ReaderRole::View ? p.view_subscriber() : p.subscriber()) {
    reader_ = subscriber_->create_datareader(p.topic<typename Topic<Msg>::PubSubType>(name_),
                                             p.reader_qos(Topic<Msg>::spec.kind, role), this);
    if (reader_ == nullptr) throw DdsError("cannot create reader for " + name_);
  }
  int matched_writers() const { return matched_count_.load(); }
  // Changes whenever a writer matches or unmatches, and when a sample comes from another writer
  // than the one before it (two writers taking turns).
  std::uint64_t writers_generation() const { return generation_.load(); }
  // The matched writers that are alive (a dead process's on this host is not), the longest
  // matched first, each with when it matched and when it was last heard from.
  std::vector<WriterSeen> live_writers() const {
    std::vector<std::pair<eprosima::fastrtps::rtps::GUID_t, Seen>> matched;
    {
      // Copied out: naming a writer asks discovery (a lock of its own, and allocation), and the
      // listener takes this lock for every sample.
      std::lock_guard<std::mutex> lock(matched_mutex_);
      matched.assign(matched_.begin(), matched_.end());
    }
    std::vector<WriterSeen> live;
    for (const auto& [guid, seen] : matched) {
      WriterSeen w{{}, seen.matched, seen.last};
      if (!participant_.discovery().describe_writer(guid, w.who)) continue;
      if (seen.undecodable > 0 && seen.decoded == 0)
        w.who.note = "none of its " + std::to_string(seen.undecodable) +
                     " samples decode: a type of the same name with another layout?";
      live.push_back(std::move(w));
    }
    std::sort(live.begin(), live.end(), [](const auto& x, const auto& y) { return x.matched < y.matched; });
    return live;
  }
  const std::string& topic() const { return name_; }
  ~Reader() {
    if (late_.exchange(false)) participant_.qos_events().input_late(false);
    reader_->set_listener(nullptr);
    subscriber_->delete_datareader(reader_);
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

 private:
  void on_subscription_matched(eprosima::fastdds::dds::DataReader*,
                               const eprosima::fastdds::dds::SubscriptionMatchedStatus& st) override {
    std::lock_guard<std::mutex> lock(matched_mutex_);
    const auto guid = eprosima::fastrtps::rtps::iHandle2GUID(st.last_publication_handle);
    if (st.current_count_change > 0)
      matched_[guid] = Seen{std::chrono::steady_clock::now(), std::chrono::steady_clock::now(), 0, 0};
    else if (st.current_count_change < 0)
      matched_.erase(guid);
    matched_count_.store(static_cast<int>(matched_.size()));
    ++generation_;
  }

  // A sample (or one that did not decode) from `handle`: when it was last heard from.
  void heard_from(const eprosima::fastrtps::rtps::InstanceHandle_t& handle, bool decoded) {
    const auto guid = eprosima::fastrtps::rtps::iHandle2GUID(handle);
    std::lock_guard<std::mutex> lock(matched_mutex_);
    const auto it = matched_.find(guid);
    if (it != matched_.end()) {
      it->second.last = std::chrono::steady_clock::now();
      ++(decoded ? it->second.decoded : it->second.undecodable);
    }
    if (guid != last_sender_) {
      last_sender_ = guid;
      ++generation_;
    }
  }

  // Once per spell of silence, as for the writer.
  void on_requested_deadline_missed(eprosima::fastdds::dds::DataReader*,
                                    const eprosima::fastdds::dds::RequestedDeadlineMissedStatus&) override {
    if (late_.exchange(true)) return;
    participant_.qos_events().input_late(true);
    participant_.qos_events().deadline_missed(name_ + ": requested deadline missed: nothing received for " +
                                              deadline_text(participant_.settings().command_deadline));
  }
  void on_liveliness_changed(eprosima::fastdds::dds::DataReader*,
                             const eprosima::fastdds::dds::LivelinessChangedStatus& st) override {
    if (st.not_alive_count_change > 0)
      participant_.qos_events().liveliness_lost(name_ + ": a writer lost its liveliness (no sign of life for " +
                                                deadline_text(participant_.settings().liveliness_lease) + "); " +
                                                std::to_string(st.alive_count) + " alive");
  }

  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
    eprosima::fastdds::dds::SampleInfo info;
    using Checked = CheckedType<typename Topic<Msg>::PubSubType>;
    Checked::refused() = false;
    while (reader->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (Checked::refused()) {
        Checked::refused() = false;
        sample_ = Sample{};
        heard_from(info.publication_handle, false);
        PeerWriter w;
        const bool known = participant_.discovery().describe_writer(
            eprosima::fastrtps::rtps::iHandle2GUID(info.publication_handle), w);
        participant_.qos_events().malformed_sample(
            name_ + ": dropped a sample from " + (known ? w.describe() : std::string("an unknown writer")) +
            " whose bytes are not a " + reader->type().get_type_name() + " (its CDR does not deserialise)");
        continue;
      }
      if (!info.valid_data) continue;
      heard_from(info.publication_handle, true);
      if (late_.load(std::memory_order_relaxed) && late_.exchange(false)) participant_.qos_events().input_late(false);
      on_sample_(sample_, info.source_timestamp.to_ns());
    }
  }

  Participant& participant_;
  TimedCallback on_sample_;
  std::string name_;
  eprosima::fastdds::dds::Subscriber* subscriber_;
  struct Seen {
    std::chrono::steady_clock::time_point matched, last;  // last: its newest sample, or `matched`
    std::uint64_t decoded, undecodable;
  };
  mutable std::mutex matched_mutex_;
  std::map<eprosima::fastrtps::rtps::GUID_t, Seen> matched_;
  eprosima::fastrtps::rtps::GUID_t last_sender_;
  std::atomic<int> matched_count_{0};
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<bool> late_{false};  // a deadline missed, and nothing received since
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  Sample sample_{};
};

}  // namespace facetrack::runtime

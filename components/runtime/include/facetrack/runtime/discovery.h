// Who else is on the domain: every participant a facetrack participant discovers, with the host
// and process it says it runs in, and every writer with its topic. The robot's one-writer rule
// is built on it: a process that would publish a topic someone else already publishes for the same
// robot refuses to start, and the driver stops while a second writer sends it commands.
//
// Inputs:  Fast DDS discovery callbacks; each facetrack participant announces
//          "host=<hostname>;pid=<pid>" in its USER_DATA (other vendors' participants announce
//          nothing and are named by their participant name alone).
// Outputs: the live writers of a topic, each named "<participant> on <host>, pid <pid>".
// A participant of a dead process on this host (pid gone) is not live, though discovery keeps it
// until its lease ends: a restarted component is never refused because of its predecessor.
#pragma once

#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace facetrack::runtime {

class QosEvents;

// This process's USER_DATA text.
std::string own_user_data();
// The name of this host.
const std::string& host_name();

struct PeerWriter {
  std::string participant;  // its participant name ("facetrack.<robot>.<component>", or another tool's)
  std::string host;         // "" when the participant did not say
  int pid = 0;              // 0 when the participant did not say
  std::string note;         // what a reader saw of it (its samples do not decode), or ""
  std::string describe() const;
};

// One writer or reader discovery has shown, for the topic tools.
struct Endpoint {
  std::string topic;
  std::string type;
  bool writer = false;
  PeerWriter owner;  // its participant, host and pid
};

class Discovery : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  // Every live participant outside this process.
  std::vector<PeerWriter> peers() const;
  // Every endpoint outside this process that is alive, in discovery order of topics.
  std::vector<Endpoint> endpoints() const;
  // Changes whenever discovery does.
  std::uint64_t generation() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return generation_;
  }
  // Waits until `deadline` for discovery to change; false at the deadline.
  bool wait_for_change(std::chrono::steady_clock::time_point deadline) const;

  // Waits until `deadline` for discovery to show, outside this process and alive, a writer of
  // one of `topics` or a participant named one of `participants` (a facetrack component of the
  // same robot: known from its announcement, before its writers are); returns that topic or
  // participant name, or "" (and `who` untouched) when none appeared.
  std::string wait_for_foreign_writer(const std::vector<std::string>& topics,
                                      const std::vector<std::string>& participants,
                                      std::chrono::steady_clock::time_point deadline, PeerWriter& who) const;
  // Waits until `deadline` until every live participant outside this process has shown at least
  // one endpoint and discovery has been quiet for `quiet`: a reader that discovery has begun to
  // announce has then matched. True when it settled, false at the deadline.
  bool wait_for_peer_endpoints(std::chrono::steady_clock::time_point deadline, std::chrono::milliseconds quiet) const;
  // The writer with this GUID (as a matched-status instance handle names it), if known and alive.
  bool describe_writer(const eprosima::fastrtps::rtps::GUID_t& guid, PeerWriter& out) const;

  // Where a participant that DDS Security refuses is reported (set before the participant exists).
  void report_refusals_to(QosEvents* events) { refusals_ = events; }

  void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;
#if HAVE_SECURITY
  void onParticipantAuthentication(eprosima::fastdds::dds::DomainParticipant*,
                                   eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override;
#endif
  void on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override;
  void on_subscriber_discovery(eprosima::fastdds::dds::DomainParticipant*,
                               eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override;

 private:
  struct Peer {
    std::string name, host;
    int pid = 0;
  };
  bool alive(const Peer& p) const;
  PeerWriter writer_of(const Peer& p) const { return {p.name, p.host, p.pid, {}}; }

  // Writers of `topic` that are alive and not in this process (mutex_ held).
  std::vector<PeerWriter> foreign_writers_locked(const std::string& topic) const;

  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  std::map<eprosima::fastrtps::rtps::GuidPrefix_t, Peer> peers_;
  std::map<eprosima::fastrtps::rtps::GUID_t, std::string> writers_;  // GUID → topic
  struct Seen {
    std::string topic, type;
    bool writer = false;
  };
  std::map<eprosima::fastrtps::rtps::GUID_t, Seen> endpoints_;  // writers and readers
  std::uint64_t generation_ = 0;
  QosEvents* refusals_ = nullptr;
};

}  // namespace facetrack::runtime

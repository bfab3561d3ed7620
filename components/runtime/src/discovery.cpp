#include "facetrack/runtime/discovery.h"

#include "facetrack/runtime/dds.h"

#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>
#include <fastdds/rtps/reader/ReaderDiscoveryInfo.h>
#include <fastdds/rtps/writer/WriterDiscoveryInfo.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <sstream>

namespace facetrack::runtime {

namespace {

bool in_view_partition(const eprosima::fastdds::dds::PartitionQosPolicy& p) {
  for (const auto& name : p.names())
    if (name == kViewPartition) return true;
  return false;
}

}  // namespace

using eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
using eprosima::fastrtps::rtps::ReaderDiscoveryInfo;
using eprosima::fastrtps::rtps::WriterDiscoveryInfo;

const std::string& host_name() {
  static const std::string name = [] {
    char buf[256] = {};
    return ::gethostname(buf, sizeof buf - 1) == 0 ? std::string(buf) : std::string("unknown");
  }();
  return name;
}

std::string own_user_data() { return "host=" + host_name() + ";pid=" + std::to_string(::getpid()); }

std::string PeerWriter::describe() const {
  std::string s = participant.empty() ? "an unnamed participant" : participant;
  if (!host.empty()) s += " on " + host;
  if (pid != 0) s += ", pid " + std::to_string(pid);
  if (!note.empty()) s += " (" + note + ")";
  return s;
}

bool Discovery::alive(const Peer& p) const {
  if (p.pid == 0 || p.host != host_name()) return true;  // elsewhere: its lease says
  return ::kill(p.pid, 0) == 0 || errno == EPERM;
}

void Discovery::on_participant_discovery(eprosima::fastdds::dds::DomainParticipant*, ParticipantDiscoveryInfo&& info) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto& prefix = info.info.m_guid.guidPrefix;
  if (info.status == ParticipantDiscoveryInfo::REMOVED_PARTICIPANT ||
      info.status == ParticipantDiscoveryInfo::DROPPED_PARTICIPANT) {
    peers_.erase(prefix);
    for (auto it = writers_.begin(); it != writers_.end();)
      it = it->first.guidPrefix == prefix ? writers_.erase(it) : std::next(it);
    for (auto it = endpoints_.begin(); it != endpoints_.end();)
      it = it->first.guidPrefix == prefix ? endpoints_.erase(it) : std::next(it);
    ++generation_;
    changed_.notify_all();
    return;
  }
  Peer peer;
  peer.name = info.info.m_participantName.to_string();
  const auto& data = info.info.m_userData.data_vec();
  std::istringstream fields(std::string(data.begin(), data.end()));
  for (std::string field; std::getline(fields, field, ';');) {
    if (field.rfind("host=", 0) == 0) peer.host = field.substr(5);
    if (field.rfind("pid=", 0) == 0) peer.pid = std::atoi(field.c_str() + 4);
  }
  peers_[prefix] = peer;
  ++generation_;
  changed_.notify_all();
}

#if HAVE_SECURITY
void Discovery::onParticipantAuthentication(eprosima::fastdds::dds::DomainParticipant*,
                                            eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) {
  using Info = eprosima::fastrtps::rtps::ParticipantAuthenticationInfo;
  if (info.status != Info::UNAUTHORIZED_PARTICIPANT || refusals_ == nullptr) return;
  // Before authentication a participant has shown nothing but its GUID: its prefix is all there
  // is to name it by (the same prefix `tshark` shows in the RTPS header).
  std::ostringstream prefix;
  prefix << info.guid.guidPrefix;
  refusals_->participant_refused("DDS Security refused participant " + prefix.str() +
                                 ": it has no certificate, or one this keystore's identity CA did not sign, or its "
                                 "handshake did not complete; nothing is exchanged with it");
}
#endif

void Discovery::on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant*, WriterDiscoveryInfo&& info) {
  // A live viewer's tap (view_tap.h) is no writer of the topic for the one-writer rule or the tools:
  // only a viewer's reader, in its partition, ever matches it.
  if (in_view_partition(info.info.m_qos.m_partition)) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (info.status == WriterDiscoveryInfo::REMOVED_WRITER) {
    writers_.erase(info.info.guid());
    endpoints_.erase(info.info.guid());
  } else {
    writers_[info.info.guid()] = info.info.topicName().to_string();
    endpoints_[info.info.guid()] = {info.info.topicName().to_string(), info.info.typeName().to_string(), true};
  }
  ++generation_;
  changed_.notify_all();
}

void Discovery::on_subscriber_discovery(eprosima::fastdds::dds::DomainParticipant*, ReaderDiscoveryInfo&& info) {
  if (in_view_partition(info.info.m_qos.m_partition)) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (info.status == ReaderDiscoveryInfo::REMOVED_READER)
    endpoints_.erase(info.info.guid());
  else
    endpoints_[info.info.guid()] = {info.info.topicName().to_string(), info.info.typeName().to_string(), false};
  ++generation_;
  changed_.notify_all();
}

std::vector<PeerWriter> Discovery::peers() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<PeerWriter> out;
  for (const auto& [prefix, peer] : peers_)
    if (alive(peer) && !(peer.pid == ::getpid() && peer.host == host_name())) out.push_back(writer_of(peer));
  return out;
}

std::vector<Endpoint> Discovery::endpoints() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<Endpoint> out;
  for (const auto& [guid, seen] : endpoints_) {
    const auto peer = peers_.find(guid.guidPrefix);
    const Peer p = peer != peers_.end() ? peer->second : Peer{};
    if (!alive(p) || (p.pid == ::getpid() && p.host == host_name())) continue;
    out.push_back({seen.topic, seen.type, seen.writer, writer_of(p)});
  }
  return out;
}

bool Discovery::wait_for_change(std::chrono::steady_clock::time_point deadline) const {
  std::unique_lock<std::mutex> lock(mutex_);
  const std::uint64_t seen = generation_;
  return changed_.wait_until(lock, deadline, [&] { return generation_ != seen; });
}

bool Discovery::wait_for_peer_endpoints(std::chrono::steady_clock::time_point deadline,
                                        std::chrono::milliseconds quiet) const {
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    bool all_shown = true;
    for (const auto& [prefix, peer] : peers_) {
      if (!alive(peer) || (peer.pid == ::getpid() && peer.host == host_name())) continue;
      const auto first = endpoints_.lower_bound(eprosima::fastrtps::rtps::GUID_t(prefix, 0u));
      if (first == endpoints_.end() || first->first.guidPrefix != prefix) all_shown = false;
    }
    const std::uint64_t seen = generation_;
    const auto until = std::min(deadline, std::chrono::steady_clock::now() + quiet);
    const bool changed = changed_.wait_until(lock, until, [&] { return generation_ != seen; });
    if (!changed && all_shown && until < deadline) return true;
    if (std::chrono::steady_clock::now() >= deadline) return false;
  }
}

std::string Discovery::wait_for_foreign_writer(const std::vector<std::string>& topics,
                                               const std::vector<std::string>& participants,
                                               std::chrono::steady_clock::time_point deadline, PeerWriter& who) const {
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    for (const auto& [prefix, peer] : peers_) {
      if (!alive(peer) || (peer.pid == ::getpid() && peer.host == host_name())) continue;
      for (const auto& name : participants)
        if (peer.name == name) {
          who = writer_of(peer);
          return name;
        }
    }
    for (const auto& topic : topics) {
      const auto found = foreign_writers_locked(topic);
      if (!found.empty()) {
        who = found.front();
        return topic;
      }
    }
    // Discovery has no "complete": every event is looked at until the deadline.
    if (changed_.wait_until(lock, deadline) == std::cv_status::timeout) return "";
  }
}

std::vector<PeerWriter> Discovery::foreign_writers_locked(const std::string& topic) const {
  std::vector<PeerWriter> found;
  for (const auto& [guid, name] : writers_) {
    if (name != topic) continue;
    const auto peer = peers_.find(guid.guidPrefix);
    Peer p = peer != peers_.end() ? peer->second : Peer{};
    if (!alive(p)) continue;
    if (p.pid == ::getpid() && p.host == host_name()) continue;  // composed: our own components
    found.push_back(writer_of(p));
  }
  return found;
}

bool Discovery::describe_writer(const eprosima::fastrtps::rtps::GUID_t& guid, PeerWriter& out) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto peer = peers_.find(guid.guidPrefix);
  if (peer == peers_.end()) {
    out = PeerWriter{};
    return true;  // not discovered yet (or another vendor's): count it
  }
  if (!alive(peer->second)) return false;
  out = writer_of(peer->second);
  return true;
}

}  // namespace facetrack::runtime

#include "facetrack/runtime/dds.h"

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include <tinyxml2.h>

#include "facetrack/runtime/security.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include <set>

namespace facetrack::runtime {

using namespace eprosima::fastdds::dds;

std::string profile_file_error(const std::string& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) return file + ": no such file";
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(file.c_str()) != tinyxml2::XML_SUCCESS) {
    // ErrorStr() is "Error=<name> ErrorID=<n> (0x..) Line number=<n>: <detail>": keep the detail.
    std::string detail = doc.ErrorStr();
    const auto colon = detail.find(": ");
    detail = colon == std::string::npos ? std::string() : " (" + detail.substr(colon + 2) + ")";
    return file + ":" + std::to_string(doc.ErrorLineNum()) + ": invalid XML: " + doc.ErrorName() + detail;
  }
  const tinyxml2::XMLElement* root = doc.RootElement();
  if (root == nullptr || (std::string(root->Name()) != "dds" && std::string(root->Name()) != "profiles"))
    return file + ": not a Fast DDS profiles file (the root element must be <dds> or <profiles>)";
  return "";
}

namespace {

const tinyxml2::XMLElement* find_element(const tinyxml2::XMLElement* e, const char* name) {
  for (; e != nullptr; e = e->NextSiblingElement()) {
    if (std::string(e->Name()) == name) return e;
    if (const auto* inside = find_element(e->FirstChildElement(), name)) return inside;
  }
  return nullptr;
}

}  // namespace

std::optional<DiscoveryServer> discovery_server_of(const std::string& file) {
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(file.c_str()) != tinyxml2::XML_SUCCESS) throw DdsError(profile_file_error(file));
  const auto* server = find_element(doc.RootElement(), "RemoteServer");
  if (server == nullptr) return std::nullopt;
  const std::string where = file + ":" + std::to_string(server->GetLineNum()) + ": RemoteServer: ";
  const char* prefix = server->Attribute("prefix");
  unsigned bytes[12];
  if (prefix == nullptr ||
      std::sscanf(prefix, "%x.%x.%x.%x.%x.%x.%x.%x.%x.%x.%x.%x", &bytes[0], &bytes[1], &bytes[2], &bytes[3], &bytes[4],
                  &bytes[5], &bytes[6], &bytes[7], &bytes[8], &bytes[9], &bytes[10], &bytes[11]) != 12)
    throw DdsError(where + "the prefix must be 12 hex bytes, such as 44.53.00.5f.45.50.52.4f.53.49.4d.41");
  const unsigned standard[12] = {0x44, 0x53, 0, 0x5f, 0x45, 0x50, 0x52, 0x4f, 0x53, 0x49, 0x4d, 0x41};
  for (int i = 0; i < 12; ++i)
    if (i != 2 && bytes[i] != standard[i])
      throw DdsError(where +
                     "the prefix is not one `fastdds discovery -i N` uses (44.53.<N>.5f.45.50.52.4f.53.49.4d.41)");
  const auto* udp = find_element(server->FirstChildElement(), "udpv4");
  const auto* address = udp != nullptr ? udp->FirstChildElement("address") : nullptr;
  if (address == nullptr || address->GetText() == nullptr)
    throw DdsError(where + "needs a udpv4 locator with an address");
  DiscoveryServer s;
  s.id = static_cast<int>(bytes[2]);
  s.address = address->GetText();
  if (const auto* port = udp->FirstChildElement("port"); port != nullptr && port->QueryIntText(&s.port) != 0)
    throw DdsError(where + "the port must be a number");
  return s;
}

namespace {

// The factory is process-wide; each profiles file is loaded into it once.
void load_profiles_once(const std::string& file) {
  static std::mutex mutex;
  static std::set<std::string> loaded;
  std::lock_guard<std::mutex> lock(mutex);
  if (loaded.count(file)) return;
  if (const std::string bad = profile_file_error(file); !bad.empty()) throw DdsError(bad);
  if (DomainParticipantFactory::get_instance()->load_XML_profiles_file(file) != ReturnCode_t::RETCODE_OK)
    throw DdsError(file + ": Fast DDS refused the profiles (its log above says which element)");
  loaded.insert(file);
}

}  // namespace

namespace {

eprosima::fastrtps::Duration_t duration_of(double seconds);

// Each generated PubSubType registers its TypeObjects in Fast DDS's process-wide TypeObjectFactory
// when first constructed. That factory is not thread-safe, and a participant's discovery thread
// writes to it whenever it receives another participant's TypeObject. So every type is
// registered once, before the first participant exists (a tool that registered after joining a
// busy domain crashed about once in ten starts).
void register_types_once() {
  static std::once_flag once;
  std::call_once(once, [] {
    for_each_topic([](const auto& sample) {
      typename Topic<std::decay_t<decltype(sample)>>::PubSubType type;
      (void)type;
    });
  });
}

}  // namespace

Participant::Participant(const DdsSettings& settings, const std::string& component, bool lockstep)
    : settings_(settings), lockstep_(lockstep) {
  register_types_once();
  auto* factory = DomainParticipantFactory::get_instance();
  load_profiles_once(settings.profile_file);
  DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(settings.profile_name, qos) != ReturnCode_t::RETCODE_OK)
    throw DdsError(settings.profile_file + ": no participant profile named '" + settings.profile_name + "'");
  qos.name(participant_name(settings.robot, component));
  if (settings.announcement_period > 0)
    qos.wire_protocol().builtin.discovery_config.leaseDuration_announcementperiod =
        duration_of(settings.announcement_period);
  if (!settings.interfaces.empty()) {
    // Loopback too: it never leaves the host, and Fast DDS 2.9's discovery-server clients on one
    // host reach each other and a local server only through it (measured: with the whitelist
    // 10.77.0.2 alone, nothing on that host discovered anything).
    std::vector<std::string> allowed = settings.interfaces;
    if (std::find(allowed.begin(), allowed.end(), "127.0.0.1") == allowed.end()) allowed.push_back("127.0.0.1");
    for (auto& t : qos.transport().user_transports)
      if (auto udp = std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(t))
        udp->interfaceWhiteList = allowed;
  }
  if (!settings.shared_memory) {
    auto& transports = qos.transport().user_transports;
    transports.erase(
        std::remove_if(transports.begin(), transports.end(),
                       [](const auto& t) {
                         return std::dynamic_pointer_cast<eprosima::fastdds::rtps::SharedMemTransportDescriptor>(t) !=
                                nullptr;
                       }),
        transports.end());
  }
  if (!settings.keystore.empty()) {
    // Authentication, access control and encryption, each a builtin plugin of Fast DDS 2.9.
    const auto f = security::files_of(settings.keystore, settings.identity.empty() ? component : settings.identity);
    auto& p = qos.properties().properties();
    const auto add = [&p](const std::string& name, const std::string& value) { p.emplace_back(name, value); };
    add("dds.sec.auth.plugin", "builtin.PKI-DH");
    add("dds.sec.auth.builtin.PKI-DH.identity_ca", "file://" + f.identity_ca);
    add("dds.sec.auth.builtin.PKI-DH.identity_certificate", "file://" + f.certificate);
    add("dds.sec.auth.builtin.PKI-DH.private_key", "file://" + f.private_key);
    add("dds.sec.access.plugin", "builtin.Access-Permissions");
    add("dds.sec.access.builtin.Access-Permissions.permissions_ca", "file://" + f.permissions_ca);
    add("dds.sec.access.builtin.Access-Permissions.governance", "file://" + f.governance);
    add("dds.sec.access.builtin.Access-Permissions.permissions", "file://" + f.permissions);
    add("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
  }
  // Who this participant is, for the one-writer check of whoever discovers it (discovery.h).
  const std::string who = own_user_data();
  qos.user_data().data_vec(std::vector<eprosima::fastrtps::rtps::octet>(who.begin(), who.end()));
  // No statuses: the listener is for discovery, which Fast DDS reports whatever the mask.
  discovery_.report_refusals_to(&qos_events_);
  participant_ =
      factory->create_participant(static_cast<DomainId_t>(settings.domain), qos, &discovery_, StatusMask::none());
  if (participant_ == nullptr)
    throw DdsError("cannot create the DDS participant for " + component + " on domain " +
                   std::to_string(settings.domain) + " with profile " + settings.profile_file);
  publisher_ = participant_->create_publisher(PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
  if (publisher_ == nullptr || subscriber_ == nullptr)
    throw DdsError("cannot create publisher or subscriber for " + component);
}

namespace {

// The participant's one publisher or subscriber in kViewPartition, made on first use.
template <class Entity, class Qos, class Make>
Entity* in_view_partition(std::mutex& mutex, Entity*& made, Qos q, Make make, const char* what) {
  std::lock_guard<std::mutex> lock(mutex);
  if (made == nullptr) {
    q.partition().push_back(kViewPartition);
    made = make(q);
    if (made == nullptr) throw DdsError(std::string("cannot create the ") + what + " of partition " + kViewPartition);
  }
  return made;
}

}  // namespace

Publisher* Participant::view_publisher() {
  return in_view_partition(
      mutex_, view_publisher_, PUBLISHER_QOS_DEFAULT,
      [this](const PublisherQos& q) { return participant_->create_publisher(q); }, "publisher");
}

Subscriber* Participant::view_subscriber() {
  return in_view_partition(
      mutex_, view_subscriber_, SUBSCRIBER_QOS_DEFAULT,
      [this](const SubscriberQos& q) { return participant_->create_subscriber(q); }, "subscriber");
}

Participant::~Participant() {
  if (participant_ == nullptr) return;
  participant_->delete_contained_entities();
  DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

void Participant::announce_types(TypeSupport& type) {
  // Fast DDS 2.9 serialises PID_TYPE_INFORMATION (0x0075) in a form stock Cyclone DDS 0.10 rejects
  // ("pid 75 (TYPE_INFORMATION) invalid"), and Cyclone then ignores the whole endpoint. The
  // TypeObject (PID 0x0072) is kept: Cyclone skips it, and tools that read it still can.
  type->auto_fill_type_information(false);
  type->auto_fill_type_object(true);
}

std::string deadline_text(double seconds) {
  char text[32];
  std::snprintf(text, sizeof text, "%g s", seconds);
  return text;
}

namespace {

eprosima::fastrtps::Duration_t duration_of(double seconds) {  // declared above
  const auto whole = static_cast<std::int32_t>(seconds);
  return eprosima::fastrtps::Duration_t(whole, static_cast<std::uint32_t>((seconds - whole) * 1e9));
}

// Writers and readers of a topic kind get the same QoS, so they always match (docs/topics.md).
template <class Qos>
Qos topic_qos(Qos q, TopicKind kind, bool lockstep, const DdsSettings& dds, bool writer) {
  // Fast DDS 2.9 also delivers between processes of one host by data sharing (its own shared
  // memory, whatever the transports) for plain types with keep-last history. UDP only must mean
  // UDP only: a capture then sees every sample, and a restarted process never waits on a segment
  // its predecessor left.
  if (!dds.shared_memory) q.data_sharing().off();
  q.reliability().kind = RELIABLE_RELIABILITY_QOS;
  q.history().kind = KEEP_LAST_HISTORY_QOS;
  q.durability().kind = VOLATILE_DURABILITY_QOS;
  if (kind == TopicKind::Status) {
    // Readers keep a few: one per writer would drop a change between two takes.
    q.history().depth = writer ? 1 : 8;
    q.durability().kind = TRANSIENT_LOCAL_DURABILITY_QOS;
    return q;
  }
  if (lockstep) {
    // Every sample, to a reader that joins late too: the run cannot deadlock on discovery order,
    // and a recorder that matched late still gets the run from its first frame.
    const auto depth = static_cast<std::int32_t>(
        std::clamp<std::uint32_t>(dds.lockstep_history, 32, DdsSettings::kMaxLockstepHistory));
    q.history().depth = depth;
    // Fast DDS refuses a history deeper than its resource limits (400 per instance by default);
    // memory is still taken only as samples come.
    q.resource_limits().max_samples = depth;
    q.resource_limits().max_samples_per_instance = depth;
    q.resource_limits().allocated_samples = std::min(depth, 100);
    q.durability().kind = TRANSIENT_LOCAL_DURABILITY_QOS;
    return q;
  }
  switch (kind) {
    case TopicKind::Command:
      q.history().depth = 1;
      // Writers promise a deadline and a lease, and readers ask for the same, so both ends hear
      // of a silence or a dead writer. (A reader that must match any writer asks for neither:
      // Reader with ReaderRole::AnyWriter.)
      q.deadline().period = duration_of(dds.command_deadline);
      q.liveliness().kind = AUTOMATIC_LIVELINESS_QOS;
      q.liveliness().lease_duration = duration_of(dds.liveliness_lease);
      // Fast DDS asserts an automatic writer's liveliness this often; well inside the lease.
      q.liveliness().announcement_period = duration_of(dds.liveliness_lease / 4);
      break;
    case TopicKind::Observation:
      q.reliability().kind = BEST_EFFORT_RELIABILITY_QOS;
      q.history().depth = 1;
      break;
    case TopicKind::State:
    case TopicKind::Status:
      q.history().depth = 8;
      break;
  }
  return q;
}

}  // namespace

DataWriterQos Participant::writer_qos(TopicKind kind) const {
  return topic_qos(DATAWRITER_QOS_DEFAULT, kind, lockstep_, settings_, true);
}

DataWriterQos Participant::view_writer_qos() const {
  // What a viewer needs of a tap: the newest sample, once; a lost one is replaced by the next.
  DataWriterQos q = DATAWRITER_QOS_DEFAULT;
  if (!settings_.shared_memory) q.data_sharing().off();
  q.reliability().kind = BEST_EFFORT_RELIABILITY_QOS;
  q.history().kind = KEEP_LAST_HISTORY_QOS;
  q.history().depth = 1;
  q.durability().kind = VOLATILE_DURABILITY_QOS;
  return q;
}

DataReaderQos Participant::reader_qos(TopicKind kind, ReaderRole role) const {
  if (role == ReaderRole::Observer) return observer_qos(kind);
  // A tap's reader differs from a viewer's only by its subscriber's partition (taps write no status).
  if (role == ReaderRole::Viewer || role == ReaderRole::View) {
    DataReaderQos q = observer_qos(kind);
    if (kind != TopicKind::Status) q.reliability().kind = BEST_EFFORT_RELIABILITY_QOS;
    return q;
  }
  DataReaderQos q = topic_qos(DATAREADER_QOS_DEFAULT, kind, lockstep_, settings_, false);
  if (role == ReaderRole::AnyWriter) {
    // Asks no deadline and no lease: a writer that promises neither (another vendor's tool with
    // default QoS) still matches, so it can be seen, refused and counted.
    q.deadline() = DeadlineQosPolicy();
    q.liveliness() = LivelinessQosPolicy();
  }
  return q;
}

DataReaderQos Participant::observer_qos(TopicKind kind) const {
  // Requests the least each QoS allows: no deadline, no lease, volatile, best effort where a
  // writer may be best effort. A status reader is transient-local to get each component's last.
  DataReaderQos q = DATAREADER_QOS_DEFAULT;
  if (!settings_.shared_memory) q.data_sharing().off();
  q.reliability().kind = kind == TopicKind::Observation ? BEST_EFFORT_RELIABILITY_QOS : RELIABLE_RELIABILITY_QOS;
  q.history().kind = KEEP_LAST_HISTORY_QOS;
  q.history().depth = 64;
  q.durability().kind = kind == TopicKind::Status ? TRANSIENT_LOCAL_DURABILITY_QOS : VOLATILE_DURABILITY_QOS;
  return q;
}

}  // namespace facetrack::runtime

#include "facetrack/runtime/dds.h"

#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include <algorithm>

#include <set>

namespace facetrack::runtime {

using namespace eprosima::fastdds::dds;

namespace {

// The factory is process-wide; each profiles file is loaded into it once.
void load_profiles_once(const std::string& file) {
  static std::mutex mutex;
  static std::set<std::string> loaded;
  std::lock_guard<std::mutex> lock(mutex);
  if (loaded.count(file)) return;
  if (DomainParticipantFactory::get_instance()->load_XML_profiles_file(file) != ReturnCode_t::RETCODE_OK)
    throw DdsError(file + ": cannot load the Fast DDS XML profiles file");
  loaded.insert(file);
}

}  // namespace

Participant::Participant(const DdsSettings& settings, const std::string& component, bool lockstep)
    : settings_(settings), lockstep_(lockstep) {
  auto* factory = DomainParticipantFactory::get_instance();
  load_profiles_once(settings.profile_file);
  DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(settings.profile_name, qos) != ReturnCode_t::RETCODE_OK)
    throw DdsError(settings.profile_file + ": no participant profile named '" + settings.profile_name + "'");
  qos.name(participant_name(settings.robot, component));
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
  // Who this participant is, for the one-writer check of whoever discovers it (discovery.h).
  const std::string who = own_user_data();
  qos.user_data().data_vec(std::vector<eprosima::fastrtps::rtps::octet>(who.begin(), who.end()));
  // No statuses: the listener is for discovery, which Fast DDS reports whatever the mask.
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

// Writers and readers of a topic kind get the same reliability, history and durability.
template <class Qos>
static Qos topic_qos(Qos q, TopicKind kind, bool lockstep, int status_depth) {
  q.reliability().kind = RELIABLE_RELIABILITY_QOS;
  q.history().kind = KEEP_LAST_HISTORY_QOS;
  if (kind == TopicKind::Status) {
    q.history().depth = status_depth;
    q.durability().kind = TRANSIENT_LOCAL_DURABILITY_QOS;
  } else {
    q.history().depth = 32;
    q.durability().kind = lockstep ? TRANSIENT_LOCAL_DURABILITY_QOS : VOLATILE_DURABILITY_QOS;
  }
  return q;
}

DataWriterQos Participant::writer_qos(TopicKind kind) const {
  return topic_qos(DATAWRITER_QOS_DEFAULT, kind, lockstep_, 1);
}

DataReaderQos Participant::reader_qos(TopicKind kind) const {
  // Readers keep a few status samples: one per writer would drop a change between two takes.
  return topic_qos(DATAREADER_QOS_DEFAULT, kind, lockstep_, 8);
}

}  // namespace facetrack::runtime

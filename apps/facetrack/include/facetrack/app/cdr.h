// A topic's samples as the CDR bytes on the wire (encapsulation header included), and back:
// what record, replay and the bridge carry, so an outside reader decodes them as the robot wrote them.
#pragma once

#include <algorithm>
#include <string>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "facetrack/runtime/topics.h"

namespace facetrack::app {

// A sample's CDR bytes, encapsulation header included: what its writer put on the wire.
template <class Msg>
std::string serialized(const Msg& s) {
  typename runtime::Topic<Msg>::PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(const_cast<Msg*>(&s))());
  if (!type.serialize(const_cast<Msg*>(&s), &payload)) return {};
  return std::string(reinterpret_cast<const char*>(payload.data), payload.length);
}

// The sample those bytes hold, or false when they are not exactly one such sample (they must
// serialise back to the same bytes: trailing or missing bytes are refused too).
template <class Msg>
bool deserialized(const std::string& bytes, Msg& out) {
  typename runtime::Topic<Msg>::PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(bytes.size()));
  std::copy(bytes.begin(), bytes.end(), payload.data);
  payload.length = static_cast<std::uint32_t>(bytes.size());
  try {
    if (!type.deserialize(&payload, &out)) return false;
  } catch (...) {
    return false;  // Fast CDR throws NotEnoughMemoryException on a short buffer
  }
  return serialized(out) == bytes;
}

}  // namespace facetrack::app

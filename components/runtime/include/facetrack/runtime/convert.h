// The two directions of a message conversion, for one field list per message: a component lists
// the fields its message and its core's struct share once, as copy(message_field, core_field),
// and runs that list with into_message or into_core.
#pragma once

#include <cstdint>
#include <type_traits>

namespace facetrack::runtime {

// message_field = core_field (numbers and enums converted).
inline constexpr auto into_message = [](auto& message_field, const auto& core_field) {
  message_field = static_cast<std::decay_t<decltype(message_field)>>(core_field);
};
// core_field = message_field.
inline constexpr auto into_core = [](const auto& message_field, auto& core_field) {
  core_field = static_cast<std::decay_t<decltype(core_field)>>(message_field);
};

// A message stamped with a capture time and sequence number, its other fields from `core` through
// the field list `fields(message, core, copy)`.
template <class Msg, class Core, class Fields>
Msg stamped_message(const Core& core, std::int64_t stamp_ns, std::uint32_t seq, Fields fields) {
  Msg m;
  m.stamp_ns(stamp_ns);
  m.seq(seq);
  fields(m, core, into_message);
  return m;
}

// A core struct from a message through the same field list.
template <class Core, class Msg, class Fields>
Core core_of(const Msg& m, Fields fields) {
  Core c;
  fields(m, c, into_core);
  return c;
}

}  // namespace facetrack::runtime

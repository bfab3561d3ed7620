// The quantizer's messages and its core's structs, converted both ways in one place.
//
// TrackingCommand (v m/s, w rad/s, w_t rad/s; X_e px; B_i row-major) -> QuantizerInput.
// QuantizerOutput <-> WheelCommand (speeds on the grid, steps, ideal speeds, δf (15), V (12)).
#pragma once

#include <cstdint>

#include "facetrack/quantizer_robust_law/quantizer.h"
#include "facetrackPubSubTypes.h"

namespace facetrack::quantizer_robust_law {

QuantizerInput to_core(const msg::TrackingCommand& cmd);
msg::WheelCommand to_msg(const QuantizerOutput& out, std::int64_t stamp_ns, std::uint32_t seq);
// The output a WheelCommand carries (terms of (17) are not sent: zero).
QuantizerOutput to_core(const msg::WheelCommand& w);

}  // namespace facetrack::quantizer_robust_law

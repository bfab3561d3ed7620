// The tracking_controller's config keys: components.tracking_controller.* (law (11)/(22) gains,
// SI (10) threshold, limits, PID fallback, lost face, estimator). Defaults are the struct's own
// (Table I where the paper gives one).
//
// Not keys (derived once by the deployment): the intrinsics, δy and geometry of the model (3),
// the camera period, the wheel base and the per-wheel limit.
#pragma once

#include "facetrack/runtime/config_schema.h"
#include "facetrack/tracking_controller/controller.h"

namespace facetrack::tracking_controller {

void declare(config::Fields& f, TrackingControllerConfig& c);
void declare(config::Fields& f, Limits& c);
void declare(config::Fields& f, PidGains& c);
void declare(config::Fields& f, LostFace& c);
void declare(config::Fields& f, EstimatorConfig& c);

}  // namespace facetrack::tracking_controller

// The quantizer_robust_law's config keys: components.quantizer_robust_law.* (mode, the robust
// law's (17)-(18) condition and deadband, the steps ε and the limits). Defaults are the struct's
// own (Table I's ε).
//
// Not a key (derived once by the deployment): the wheel base D. A real device sets the steps.
#pragma once

#include "facetrack/quantizer_robust_law/quantizer.h"
#include "facetrack/runtime/config_schema.h"

namespace facetrack::quantizer_robust_law {

void declare(config::Fields& f, QuantizerConfig& c);

}  // namespace facetrack::quantizer_robust_law

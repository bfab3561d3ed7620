#include "facetrack/quantizer_robust_law/config.h"

namespace facetrack::quantizer_robust_law {

using config::non_negative;
using config::positive;

void declare(config::Fields& f, QuantizerConfig& c) {
  f.option("mode", c.mode,
           {{"none", QuantizationMode::None}, {"round", QuantizationMode::Round}, {"robust", QuantizationMode::Robust}},
           "robust is rounding plus the robust law (18); plain rounding at Table I's steps leaves a steady error");
  f.option("robust_condition", c.condition,
           {{"each_term", RobustCondition::EachTerm}, {"total", RobustCondition::Total}},
           "each_term: every term of (17) >= 0 | total: the paper's δf < 0 rule");
  f.field("deadband", c.deadband, "px", non_negative(),
          "the robust law rests while every |error| is within it (0: never rests, a ±ε limit cycle at rest)");
  f.field("wheel_step", c.wheel_step, "m/s", positive(), "per step (Table I's ε_l = ε_r); a real base sets it");
  f.field("tilt_step", c.tilt_step, "rad/s", positive(), "per step (Table I's ε_t); a real tilt sets it");
  f.field("wheel_speed_max", c.wheel_speed_max, "m/s", positive(), "per wheel");
  f.field("tilt_rate_max", c.tilt_rate_max, "rad/s", positive(), "");
  if (!f.reading()) return;
  if (c.wheel_step > c.wheel_speed_max) f.fail("wheel_step", "must not exceed wheel_speed_max");
  if (c.tilt_step > c.tilt_rate_max) f.fail("tilt_step", "must not exceed tilt_rate_max");
}

}  // namespace facetrack::quantizer_robust_law

// The quantizer's DDS-free core: body velocities to wheel speeds, quantized to the device's grid.
//
// Inputs:  u = (v m/s, w rad/s, w_t rad/s), B_i and X_e (px) from the controller.
// Outputs: (v_l, v_r) m/s and w_t rad/s on the grid, the same as device steps, the ideal values,
//          δf = X_e^T B_i δu of (15) in px²/s, and V = |X_e|²/2 of (12) in px².
//
// Wheel speeds follow the paper: v_l = v - D w / 2, v_r = v + D w / 2 (D the wheel base, m).
// Clamping happens before quantization, so a clamped value still lands on the grid.
//
// The robust law (17)-(18): with γ = B_iᵀ X_e, δf of (15) splits per channel as
//   δf = (γ_1/2 + γ_2/D) δv_r + (γ_1/2 - γ_2/D) δv_l + γ_3 δw_t            (17)
// The paper applies (18.a-c) when δf < 0: every channel whose term is negative moves one step ε
// against its rounding error. With robust_condition each_term (the default) the law acts on any
// negative term even when the total is ≥ 0, so every term of (17) is ≥ 0 on every step, which
// implies the paper's δf ≥ 0. Rounding leaves |δ| ≤ ε/2, so the moved error has the other sign: that term becomes
// ≥ 0, the output stays on the ε grid, and |ū* - u| ≤ 3ε/2. The paper's ε = sup |δ| is the step
// here, so ε is simply wheel_step and tilt_step (Table I: 1 cm/s and 0.028 rad/s).
#pragma once

#include <Eigen/Core>

#include <cstdint>

#include "facetrack/runtime/config_schema.h"

namespace facetrack::quantizer_robust_law {

enum class QuantizationMode {
  None,    // pass the ideal speeds through (steps are still reported)
  Round,   // nearest step
  Robust,  // nearest step, then the robust law (18)
};

// Bits of QuantizerOutput::robust_branches.
constexpr std::uint8_t kBranchLeft = 1;   // (18.a)
constexpr std::uint8_t kBranchRight = 2;  // (18.b)
constexpr std::uint8_t kBranchTilt = 4;   // (18.c)

enum class RobustCondition {
  EachTerm,  // act on every negative term of (17)
  Total,     // the paper's rule: act only when δf < 0
};

struct QuantizerConfig {
  double wheel_base = 0.40;  // m, D (Table I)
  QuantizationMode mode = QuantizationMode::Robust;
  RobustCondition condition = RobustCondition::EachTerm;
  // px: the law rests while every |error| is at most this. 0 (the paper) keeps every term of (17)
  // ≥ 0 on every step, at the price of a ±ε limit cycle at rest; a small deadband stops the
  // actuators buzzing at rest and leaves the error within it.
  double deadband = 0.0;
  double wheel_step = 0.01;      // m/s per device step (Table I's ε_l = ε_r = 1 cm/s)
  double tilt_step = 0.028;      // rad/s per device step (Table I's ε_t)
  double wheel_speed_max = 0.5;  // m/s per wheel
  double tilt_rate_max = 1.0;    // rad/s
};

// Its keys: components.quantizer_robust_law.* (the wheel base D is derived by the deployment; a
// real device sets the steps).
inline void declare(config::Fields& f, QuantizerConfig& c) {
  f.option("mode", c.mode,
           {{"none", QuantizationMode::None}, {"round", QuantizationMode::Round}, {"robust", QuantizationMode::Robust}},
           "robust is rounding plus the robust law (18); plain rounding at Table I's steps leaves a steady error");
  f.option("robust_condition", c.condition,
           {{"each_term", RobustCondition::EachTerm}, {"total", RobustCondition::Total}},
           "each_term: every term of (17) >= 0 | total: the paper's δf < 0 rule");
  f.field("deadband", c.deadband, "px", config::non_negative(),
          "the robust law rests while every |error| is within it (0: never rests, a ±ε limit cycle at rest)");
  f.field("wheel_step", c.wheel_step, "m/s", config::positive(), "per step (Table I's ε_l = ε_r); a real base sets it");
  f.field("tilt_step", c.tilt_step, "rad/s", config::positive(), "per step (Table I's ε_t); a real tilt sets it");
  f.field("wheel_speed_max", c.wheel_speed_max, "m/s", config::positive(), "per wheel");
  f.field("tilt_rate_max", c.tilt_rate_max, "rad/s", config::positive(), "");
  // That a step fits its limit is checked once the device has set it (the deployment).
}

// Values match facetrack::msg::QuantizerReason.
enum class Reason { Ok = 0, ZeroInvalidInput = 1, Clamped = 2 };

struct QuantizerInput {
  Eigen::Vector3d u = Eigen::Vector3d::Zero();
  Eigen::Matrix3d b = Eigen::Matrix3d::Zero();
  Eigen::Vector3d x_e = Eigen::Vector3d::Zero();
};

struct QuantizerOutput {
  double v_left = 0.0, v_right = 0.0, w_t = 0.0;  // on the grid
  std::int32_t left_steps = 0, right_steps = 0, tilt_steps = 0;
  double v_left_ideal = 0.0, v_right_ideal = 0.0, w_t_ideal = 0.0;  // before clamping
  double delta_f_before = 0.0;                                      // px²/s, (15) after rounding
  double delta_f_after = 0.0;                                       // px²/s, after the robust law
  Eigen::Vector3d terms = Eigen::Vector3d::Zero();                  // (17)'s terms (left, right, tilt) after the law
  double lyapunov = 0.0;
  std::uint8_t robust_branches = 0;
  Reason reason = Reason::Ok;
};

class Quantizer {
 public:
  explicit Quantizer(const QuantizerConfig& config) : config_(config) {}
  // Allocates nothing; every output is finite.
  QuantizerOutput step(const QuantizerInput& in) const;
  const QuantizerConfig& config() const { return config_; }

 private:
  QuantizerConfig config_;
};

}  // namespace facetrack::quantizer_robust_law

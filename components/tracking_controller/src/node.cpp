#include "facetrack/tracking_controller/node.h"

#include <cmath>

#include "facetrack/tracking_controller/convert.h"

namespace facetrack::tracking_controller {

TrackingControllerNode::TrackingControllerNode(const runtime::RunContext& ctx, const TrackingControllerConfig& config)
    : Component("tracking_controller", ctx),
      core_(config),
      observations_(input<msg::FaceObservation>()),
      states_(input<msg::RobotState>()),
      persons_(config.velocity_source == VelocitySource::Truth ? &input<msg::PersonState>() : nullptr),
      commands_(output<msg::TrackingCommand>()) {}

void TrackingControllerNode::run() {
  const bool truth = core_.config().velocity_source == VelocitySource::Truth;
  msg::FaceObservation pending;
  bool have_pending = false;
  while (!stopping()) {
    msg::RobotState st;
    while (states_.pop(st)) {
      state_history_.push(st);
      // When it came, on this host's clock: another host's clock may be off by more than the bound.
      last_state_at_ = std::chrono::steady_clock::now();
    }
    msg::PersonState ps;
    while (persons_ != nullptr && persons_->pop(ps)) person_history_.push(ps);
    if (!have_pending && observations_.pop(pending)) {
      ++samples_in_;
      if (commands_.answered(pending.seq())) {
        commands_.resend();  // a re-sent frame: re-send its answer
        continue;
      }
      have_pending = true;
    }
    if (!have_pending) {
      idle();
      continue;
    }
    const msg::RobotState* state = nullptr;
    const msg::PersonState* person = nullptr;
    if (ctx_.lockstep()) {
      const std::uint32_t seq = pending.seq();
      state = state_history_.find_if([seq](const msg::RobotState& s) { return s.seq() == seq; });
      person = truth ? person_history_.find(pending.stamp_ns()) : nullptr;
      if (state == nullptr || (truth && person == nullptr)) {
        idle();
        continue;
      }
    } else {
      state = state_history_.latest();
      person = truth ? person_history_.latest() : nullptr;
    }
    if (refuse_stale_state(pending, state)) {
      have_pending = false;
      continue;
    }
    model::RobotPose pose;
    const bool have_pose = state != nullptr;
    if (have_pose) {
      pose = pose_of(*state);
      if (core_.config().interpolate_capture_time) pose_at(pending.stamp_ns(), pose);
    }
    answer(pending, have_pose ? &pose : nullptr, person);
    have_pending = false;
    progress();
    if (last_frame(pending.seq())) return;
  }
}

bool TrackingControllerNode::pose_at(std::int64_t stamp_ns, model::RobotPose& pose) const {
  const msg::RobotState* before =
      state_history_.find_if([stamp_ns](const msg::RobotState& s) { return s.stamp_ns() <= stamp_ns; });
  if (before == nullptr) return false;
  const msg::RobotState* after =
      state_history_.find_oldest_if([stamp_ns](const msg::RobotState& s) { return s.stamp_ns() > stamp_ns; });
  // Exact, or nothing newer: no arithmetic, so lockstep runs stay bit-equal. Stamps too far apart
  // to subtract (a stranger's) are taken as the one before.
  std::int64_t span = 0, into = 0;
  if (before->stamp_ns() == stamp_ns || after == nullptr ||
      __builtin_sub_overflow(after->stamp_ns(), before->stamp_ns(), &span) ||
      __builtin_sub_overflow(stamp_ns, before->stamp_ns(), &into)) {
    pose = pose_of(*before);
    return true;
  }
  const double a = static_cast<double>(into) / static_cast<double>(span);
  const model::RobotPose p0 = pose_of(*before), p1 = pose_of(*after);
  pose = {p0.z + a * (p1.z - p0.z), p0.x + a * (p1.x - p0.x), p0.theta + a * (p1.theta - p0.theta),
          p0.phi + a * (p1.phi - p0.phi)};
  return true;
}

bool TrackingControllerNode::refuse_stale_state(const msg::FaceObservation& obs, const msg::RobotState* state) {
  if (ctx_.lockstep() || state == nullptr) return false;
  const double age = std::chrono::duration<double>(std::chrono::steady_clock::now() - last_state_at_).count();
  const double bound = core_.config().max_state_age;
  if (age <= bound) {
    if (stale_) {
      stale_ = false;
      clear_device_fault();
    }
    return false;
  }
  if (!stale_) {
    stale_ = true;
    core_.halt();
    set_device_fault(
        fmt::format("no RobotState for more than max_state_age ({} s): the pose is unknown; commanding zero "
                    "until a fresh one comes",
                    bound));
  }
  warn_throttled(stale_throttle_, "FaceObservation seq {} answered with zero: no RobotState for {:.3f} s", obs.seq(),
                 age);
  ControllerOutput out;
  out.mode = Mode::Stopped;
  commands_.publish(to_msg(out, obs.stamp_ns(), obs.seq(), runtime::system_now_ns()));
  return true;
}

void TrackingControllerNode::answer(const msg::FaceObservation& obs, const model::RobotPose* pose,
                                    const msg::PersonState* person) {
  ControllerOutput out;
  if (pose == nullptr) {
    out.mode = Mode::Starting;  // no tilt angle yet: never guess one
  } else {
    ControllerInput in = to_core(obs, *pose);
    if (person != nullptr) in.v_head << person->v_x(), person->v_y(), person->v_z();
    if (!ctx_.lockstep()) in.received_ns = runtime::system_now_ns();
    out = core_.step(in);
  }
  if (out.mode == Mode::InvalidInput) {
    ++samples_dropped_;
    const double age = ctx_.lockstep() ? 0.0 : seconds_between(obs.stamp_ns(), runtime::system_now_ns());
    const std::string why = fmt::format(
        "dropped FaceObservation seq {}: x_i={} y_i={} d_x={}, captured {:.3f} s ago (must be finite, a face inside "
        "the image at 0.1 to 30 m, captured at most {} s ago and at most {} s ahead); commanding zero",
        obs.seq(), obs.x_i(), obs.y_i(), obs.d_x(), age, core_.config().max_observation_age,
        core_.config().max_observation_lead);
    note_error(why);
    warn_throttled(invalid_throttle_, "{}", why);
  }
  // On the run's clock: a lockstep command is computed at its frame's simulated time.
  const std::int64_t computed = ctx_.lockstep() ? obs.stamp_ns() : runtime::system_now_ns();
  commands_.publish(to_msg(out, obs.stamp_ns(), obs.seq(), computed));
  log_progress(obs, out);
}

void TrackingControllerNode::log_progress(const msg::FaceObservation& obs, const ControllerOutput& out) {
  if (first_stamp_ns_ < 0) first_stamp_ns_ = obs.stamp_ns();
  const double t = seconds_between(first_stamp_ns_, obs.stamp_ns());
  // The epsilon keeps frame 30 at 30 Hz (0.99999999 s in integer ns) in second 1.
  const auto second = static_cast<std::int64_t>(std::floor(t + 1e-6));
  if (second == last_progress_second_) return;
  last_progress_second_ = second;
  log_->info(
      "t={:7.2f} s  x_e={:+8.3f} y_e={:+8.3f} d_e={:+8.3f} px  SI={:7.1f}  mode={:<13} "
      "v={:+.4f} m/s w={:+.4f} rad/s w_t={:+.4f} rad/s",
      t, out.x_e.x(), out.x_e.y(), out.x_e.z(), out.si, runtime::controller_mode_name(static_cast<int>(out.mode)),
      out.u.x(), out.u.y(), out.u.z());
}

}  // namespace facetrack::tracking_controller

#include "facetrack/tracking_controller/node.h"

#include <cmath>

namespace facetrack::tracking_controller {

static_assert(static_cast<int>(Mode::Tracking) == msg::CONTROLLER_TRACKING);
static_assert(static_cast<int>(Mode::NoFace) == msg::CONTROLLER_NO_FACE);
static_assert(static_cast<int>(Mode::InvalidInput) == msg::CONTROLLER_INVALID_INPUT);
static_assert(static_cast<int>(Mode::Singular) == msg::CONTROLLER_SINGULAR);

using runtime::TopicKind;

TrackingControllerNode::TrackingControllerNode(const runtime::RunContext& ctx,
                                               const TrackingControllerConfig& config,
                                               bool interpolate)
    : Component("tracking_controller", ctx),
      core_(config),
      interpolate_(interpolate),
      observations_(wakeup_),
      states_(wakeup_),
      persons_(wakeup_),
      command_writer_(participant_, topics_.tracking_command, TopicKind::Pipeline),
      command_csv_(ctx.run_dir, "tracking_command") {
  observation_reader_ = std::make_unique<runtime::Reader<msg::FaceObservationPubSubType>>(
      participant_, topics_.face_observation, TopicKind::Pipeline,
      [this](const msg::FaceObservation& s) { observations_.push(s); });
  state_reader_ = std::make_unique<runtime::Reader<msg::RobotStatePubSubType>>(
      participant_, topics_.robot_state, TopicKind::Pipeline,
      [this](const msg::RobotState& s) { states_.push(s); });
  if (config.velocity_source == VelocitySource::Truth)
    person_reader_ = std::make_unique<runtime::Reader<msg::PersonStatePubSubType>>(
        participant_, topics_.person_state, TopicKind::Pipeline,
        [this](const msg::PersonState& s) { persons_.push(s); });
}

TrackingControllerNode::~TrackingControllerNode() {
  request_stop();
  join();
  observation_reader_.reset();
  state_reader_.reset();
  person_reader_.reset();
}

void TrackingControllerNode::run() {
  const bool truth = core_.config().velocity_source == VelocitySource::Truth;
  msg::FaceObservation pending;
  bool have_pending = false;
  auto last_progress = std::chrono::steady_clock::now();
  while (!stopping()) {
    msg::RobotState st;
    while (states_.pop(st)) state_history_.push(st);
    msg::PersonState ps;
    while (persons_.pop(ps)) person_history_.push(ps);
    if (!have_pending && observations_.pop(pending)) {
      ++samples_in_;
      if (answered_any_ && pending.seq() == last_command_.seq()) {
        command_writer_.write(last_command_);  // a re-sent frame: re-send its answer
        continue;
      }
      have_pending = true;
    }
    if (!have_pending) {
      check_stall(last_progress);
      wait_for_input(std::chrono::milliseconds(100));
      continue;
    }
    const msg::RobotState* state = nullptr;
    const msg::PersonState* person = nullptr;
    if (ctx_.lockstep()) {
      const std::uint32_t seq = pending.seq();
      state = state_history_.find_if([seq](const msg::RobotState& s) { return s.seq() == seq; });
      person = truth ? person_history_.find(pending.stamp_ns()) : nullptr;
      if (state == nullptr || (truth && person == nullptr)) {
        check_stall(last_progress);
        wait_for_input(std::chrono::milliseconds(100));
        continue;
      }
    } else {
      state = state_history_.latest();
      person = truth ? person_history_.latest() : nullptr;
    }
    model::RobotPose pose;
    const bool have_pose = state != nullptr;
    if (have_pose) {
      pose = {state->z(), state->x(), state->theta(), state->phi()};
      if (interpolate_) pose_at(pending.stamp_ns(), pose);
    }
    answer(pending, have_pose ? &pose : nullptr, person);
    have_pending = false;
    last_progress = std::chrono::steady_clock::now();
    if (ctx_.lockstep() && pending.seq() + 1 >= ctx_.frames) return;
  }
}

bool TrackingControllerNode::pose_at(std::int64_t stamp_ns, model::RobotPose& pose) const {
  auto as_pose = [](const msg::RobotState& s) {
    return model::RobotPose{s.z(), s.x(), s.theta(), s.phi()};
  };
  const msg::RobotState* before =
      state_history_.find_if([stamp_ns](const msg::RobotState& s) { return s.stamp_ns() <= stamp_ns; });
  if (before == nullptr) return false;
  const msg::RobotState* after = state_history_.find_oldest_if(
      [stamp_ns](const msg::RobotState& s) { return s.stamp_ns() > stamp_ns; });
  // Exact, or nothing newer: no arithmetic, so lockstep runs stay bit-equal.
  if (before->stamp_ns() == stamp_ns || after == nullptr) {
    pose = as_pose(*before);
    return true;
  }
  const double a = static_cast<double>(stamp_ns - before->stamp_ns()) /
                   static_cast<double>(after->stamp_ns() - before->stamp_ns());
  const model::RobotPose p0 = as_pose(*before), p1 = as_pose(*after);
  pose = {p0.z + a * (p1.z - p0.z), p0.x + a * (p1.x - p0.x), p0.theta + a * (p1.theta - p0.theta),
          p0.phi + a * (p1.phi - p0.phi)};
  return true;
}

void TrackingControllerNode::answer(const msg::FaceObservation& obs, const model::RobotPose* pose,
                                    const msg::PersonState* person) {
  ControllerOutput out;
  if (pose == nullptr) {
    out.mode = Mode::Starting;  // no tilt angle yet: never guess one
  } else {
    ControllerInput in;
    in.stamp_ns = obs.stamp_ns();
    in.detected = obs.detected();
    in.x_i << obs.x_i(), obs.y_i(), obs.d_x();
    in.pose = *pose;
    if (person != nullptr) in.v_head << person->v_x(), person->v_y(), person->v_z();
    out = core_.step(in);
  }
  if (out.mode == Mode::InvalidInput) {
    ++samples_dropped_;
    warn_throttled(invalid_throttle_,
                   "dropped FaceObservation seq {}: x_i={} y_i={} d_x={} (must be finite, d_x > 0); "
                   "commanding zero",
                   obs.seq(), obs.x_i(), obs.y_i(), obs.d_x());
  }

  msg::TrackingCommand cmd;
  cmd.stamp_ns(obs.stamp_ns());
  cmd.seq(obs.seq());
  cmd.compute_ns(runtime::system_now_ns());
  cmd.v(out.u.x());
  cmd.w(out.u.y());
  cmd.w_t(out.u.z());
  cmd.x_e(out.x_e.x());
  cmd.y_e(out.x_e.y());
  cmd.d_e(out.x_e.z());
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) cmd.b_i()[static_cast<std::size_t>(3 * r + c)] = out.b(r, c);
  cmd.si(out.si);
  cmd.mode(static_cast<msg::ControllerMode>(out.mode));
  for (std::size_t j = 0; j < 3; ++j) {
    cmd.v_head()[j] = out.v_head[static_cast<Eigen::Index>(j)];
    cmd.v_head_std()[j] = out.v_head_std[static_cast<Eigen::Index>(j)];
  }
  command_writer_.write(cmd);
  command_csv_.write(cmd);
  last_command_ = cmd;
  answered_any_ = true;
  ++samples_out_;
  log_progress(obs, out);
}

void TrackingControllerNode::log_progress(const msg::FaceObservation& obs,
                                          const ControllerOutput& out) {
  if (first_stamp_ns_ < 0) first_stamp_ns_ = obs.stamp_ns();
  const double t = static_cast<double>(obs.stamp_ns() - first_stamp_ns_) * 1e-9;
  // The epsilon keeps frame 30 at 30 Hz (0.99999999 s in integer ns) in second 1.
  const auto second = static_cast<std::int64_t>(std::floor(t + 1e-6));
  if (second == last_progress_second_) return;
  last_progress_second_ = second;
  log_->info("t={:7.2f} s  x_e={:+8.3f} y_e={:+8.3f} d_e={:+8.3f} px  SI={:7.1f}  mode={:<13} "
             "v={:+.4f} m/s w={:+.4f} rad/s w_t={:+.4f} rad/s",
             t, out.x_e.x(), out.x_e.y(), out.x_e.z(), out.si, mode_name(out.mode), out.u.x(),
             out.u.y(), out.u.z());
}

}  // namespace facetrack::tracking_controller

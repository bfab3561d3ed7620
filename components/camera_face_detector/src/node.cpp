#include "facetrack/camera_face_detector/node.h"

#include <opencv2/highgui.hpp>

#include <cstdlib>
#include <stdexcept>

namespace facetrack::camera_face_detector {

using runtime::TopicKind;

namespace {

model::RobotPose pose_of(const msg::RobotState& s) {
  model::RobotPose p;
  p.z = s.z();
  p.x = s.x();
  p.theta = s.theta();
  p.phi = s.phi();
  return p;
}

}  // namespace

CameraFaceDetectorNode::CameraFaceDetectorNode(const runtime::RunContext& ctx,
                                               const CameraConfig& config)
    : Component("camera_face_detector", ctx),
      config_(config),
      states_(wakeup_),
      observation_writer_(participant_, topics_.face_observation, TopicKind::Pipeline),
      person_writer_(participant_, topics_.person_state, TopicKind::Pipeline),
      observation_csv_(ctx.run_dir, "face_observation"),
      person_csv_(ctx.run_dir, "person_state"),
      commands_(wakeup_) {
  sim_ = std::make_unique<SimProjectionSource>(config.camera, config.geometry, config.person,
                                               config.pixel_noise, config.seed);
  if (config.source == "render") {
    source_ = std::make_unique<RenderSource>(config.camera, config.geometry, config.person, config.render,
                                             config.detector);
  } else if (config.source == "camera" || config.source == "video" || config.source == "image") {
    if (ctx.lockstep()) throw std::runtime_error("camera_face_detector: source " + config.source + " runs in real time");
    source_ = std::make_unique<CaptureSource>(config.source, config.input, config.camera, config.rate,
                                              config.detector);
  } else if (config.source != "sim") {
    throw std::runtime_error("camera_face_detector: unknown source '" + config.source + "'");
  }
  state_reader_ = std::make_unique<runtime::Reader<msg::RobotStatePubSubType>>(
      participant_, topics_.robot_state, TopicKind::Pipeline,
      [this](const msg::RobotState& s) { states_.push(s); });
  if (config.view && std::getenv("DISPLAY") == nullptr && std::getenv("WAYLAND_DISPLAY") == nullptr)
    throw std::runtime_error("camera_face_detector: --view needs a display (DISPLAY is not set); try --record-video FILE");
  if (config.view || !config.record_video.empty()) {
    command_reader_ = std::make_unique<runtime::Reader<msg::TrackingCommandPubSubType>>(
        participant_, topics_.tracking_command, TopicKind::Pipeline,
        [this](const msg::TrackingCommand& c) { commands_.push(c); });
    if (!config.record_video.empty()) {
      const cv::Size size(config.camera.width, config.camera.height);
      if (!video_.open(config.record_video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), config.rate, size))
        throw std::runtime_error(config.record_video + ": cannot write video (an .avi path?)");
    }
  }
}

void CameraFaceDetectorNode::show(const FaceMeasurement& m) {
  if (!config_.view && !video_.isOpened()) return;
  msg::TrackingCommand c;
  while (commands_.pop(c)) last_command_ = c;
  const cv::Mat* frame = nullptr;
  if (auto* r = dynamic_cast<RenderSource*>(source_.get())) frame = &r->frame();
  if (auto* cap = dynamic_cast<CaptureSource*>(source_.get())) frame = &cap->frame();
  const cv::Size size(config_.camera.width, config_.camera.height);
  if (frame != nullptr && !frame->empty() && frame->size() == size && frame->type() == CV_8UC3)
    frame->copyTo(canvas_);
  else
    canvas_ = cv::Mat(size, CV_8UC3, cv::Scalar(40, 40, 40));  // the sim source has no image
  Overlay o;
  o.detected = m.detected;
  o.box = {m.left, m.top, m.width, m.height, m.confidence};
  o.si = last_command_.si();
  o.mode = runtime::controller_mode_name(static_cast<int>(last_command_.mode()));
  o.v = last_command_.v(), o.w = last_command_.w(), o.w_t = last_command_.w_t();
  draw_overlay(canvas_, config_.camera, config_.desired, o);
  if (video_.isOpened()) video_.write(canvas_);
  if (config_.view) {
    std::lock_guard<std::mutex> lock(view_mutex_);
    canvas_.copyTo(view_frame_);
    ++view_seq_;
  }
}

void CameraFaceDetectorNode::pump_gui() {
  {
    std::lock_guard<std::mutex> lock(view_mutex_);
    if (view_seq_ == shown_seq_) return;
    shown_seq_ = view_seq_;
    view_frame_.copyTo(shown_frame_);
  }
  cv::imshow("facetrack " + ctx_.dds.robot, shown_frame_);
  cv::waitKey(1);
  if (shown_++ == 0) log_->info("view: showing the frames in the window 'facetrack {}'", ctx_.dds.robot);
}

void CameraFaceDetectorNode::close_gui() {
  if (shown_ == 0) return;
  pump_gui();  // the last frame
  cv::destroyAllWindows();
  log_->info("view: {} frames shown", shown_);
}

CameraFaceDetectorNode::~CameraFaceDetectorNode() {
  request_stop();
  join();
  state_reader_.reset();
}

void CameraFaceDetectorNode::take_frame(std::uint32_t seq, std::int64_t stamp_ns,
                                        std::int64_t run_time_ns, const model::RobotPose& pose) {
  // Ground truth exists only where the person is simulated (sim and render sources).
  if (source_ == nullptr || source_->needs_pose()) {
    const PersonSample p = sim_->person(run_time_ns);
    msg::PersonState ps;
    ps.stamp_ns(stamp_ns);
    ps.seq(seq);
    ps.x(p.position.x());
    ps.y(p.position.y());
    ps.z(p.position.z());
    ps.v_x(p.velocity.x());
    ps.v_y(p.velocity.y());
    ps.v_z(p.velocity.z());
    ps.heading(p.heading);
    person_writer_.write(ps);
    person_csv_.write(ps);
    last_person_ = ps;
  }

  FaceMeasurement m = source_ ? source_->observe(run_time_ns, pose) : sim_->observe(run_time_ns, pose);
  if (auto* capture = dynamic_cast<CaptureSource*>(source_.get())) {
    if (!capture->error().empty()) {
      // Into ComponentStatus once per new error; repeats go to the throttled warning only.
      set_device_fault(capture->error());
      warn_throttled(fault_throttle_, "{}; publishing no face", capture->error());
    } else {
      clear_device_fault();
    }
    device_errors_.store(capture->skipped());
  } else if (auto* render = dynamic_cast<RenderSource*>(source_.get())) {
    device_errors_.store(render->skipped());
  }
  const double t = static_cast<double>(run_time_ns) * 1e-9;
  if (config_.occlusion_start >= 0.0 && t >= config_.occlusion_start &&
      t < config_.occlusion_start + config_.occlusion_duration)
    m = FaceMeasurement{};
  msg::FaceObservation o;
  o.stamp_ns(stamp_ns);
  o.seq(seq);
  o.detected(m.detected);
  o.x_i(m.x_i.x());
  o.y_i(m.x_i.y());
  o.d_x(m.x_i.z());
  o.box().left(m.left);
  o.box().top(m.top);
  o.box().width(m.width);
  o.box().height(m.height);
  o.confidence(m.confidence);
  o.track_id(m.track_id);
  o.face_count(m.face_count);
  observation_writer_.write(o);
  observation_csv_.write(o);
  last_observation_ = o;
  ++samples_out_;
  show(m);
}

void CameraFaceDetectorNode::run() {
  if (ctx_.lockstep()) {
    std::uint32_t k = 0;
    auto last_progress = std::chrono::steady_clock::now();
    while (!stopping() && k < ctx_.frames) {
      msg::RobotState st;
      while (states_.pop(st)) {
        ++samples_in_;
        if (k > 0 && st.seq() + 1 == k) {
          // The driver re-sent the state of the frame already taken: re-send that frame.
          person_writer_.write(last_person_);
          observation_writer_.write(last_observation_);
          continue;
        }
        state_history_.push(st);
      }
      // Frame k is delivered at t_k; it was captured delay_frames earlier (never before t = 0).
      if (state_history_.find(ctx_.stamp_of(k)) == nullptr) {
        check_stall(last_progress);
        wait_for_input(std::chrono::milliseconds(100));
        continue;
      }
      const std::uint32_t captured = k >= config_.delay_frames ? k - config_.delay_frames : 0;
      const msg::RobotState* s = state_history_.find(ctx_.stamp_of(captured));
      if (s == nullptr) throw std::runtime_error("camera delay longer than the pose history");
      take_frame(k, ctx_.stamp_of(captured), ctx_.stamp_of(captured), pose_of(*s));
      ++k;
      last_progress = std::chrono::steady_clock::now();
    }
    return;
  }
  const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / config_.rate));
  const auto start = std::chrono::steady_clock::now();
  const std::int64_t start_ns = runtime::system_now_ns();
  auto next = start;
  std::uint32_t k = 0;
  while (!stopping()) {
    const auto now = std::chrono::steady_clock::now();
    if (now < next) {
      wait_for_input(next - now);
      continue;
    }
    next += period;
    msg::RobotState st;
    while (states_.pop(st)) {
      ++samples_in_;
      state_history_.push(st);
    }
    const msg::RobotState* s = state_history_.latest();
    const bool needs_pose = source_ == nullptr || source_->needs_pose();
    if (s == nullptr && needs_pose) continue;  // no pose yet: a sim camera cannot render
    const std::int64_t stamp = runtime::system_now_ns();
    take_frame(k++, stamp, stamp - start_ns, s != nullptr ? pose_of(*s) : model::RobotPose{});
  }
}

}  // namespace facetrack::camera_face_detector

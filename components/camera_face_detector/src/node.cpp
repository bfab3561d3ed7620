#include "facetrack/camera_face_detector/node.h"

#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <opencv2/highgui.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

#include "facetrack/camera_face_detector/convert.h"

namespace facetrack::camera_face_detector {

CameraFaceDetectorNode::CameraFaceDetectorNode(const runtime::RunContext& ctx, const CameraConfig& config)
    : Component("camera_face_detector", ctx),
      config_(config),
      truth_(config.camera, config.geometry, config.person, config.pixel_noise, config.seed),
      source_(make_source(config, ctx.lockstep())),
      states_(input<msg::RobotState>()),
      observations_(output<msg::FaceObservation>()),
      persons_(output<msg::PersonState>(false)) {
  if (config.view && std::getenv("DISPLAY") == nullptr && std::getenv("WAYLAND_DISPLAY") == nullptr)
    throw std::runtime_error(
        "camera_face_detector: --view needs a display (DISPLAY is not set); try --record-video FILE");
  if (config.image_rate > 0.0) {
    // Not counted in samples_out: that stays the frames observed.
    images_ = &output<foxglove::CompressedImage>(false);
    image_period_ns_ = static_cast<std::int64_t>(1e9 / config.image_rate);
    image_msg_.frame_id("camera");
    image_msg_.format("jpeg");
  }
  if (config.view || !config.record_video.empty() || images_ != nullptr) {
    commands_ = &input<msg::TrackingCommand, 8>();
    if (!config.record_video.empty()) {
      const cv::Size size(config.camera.width, config.camera.height);
      if (!video_.open(config.record_video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), config.rate, size))
        throw std::runtime_error(config.record_video + ": cannot write video (an .avi path?)");
    }
  }
}

namespace {
// The frame with its overlay, into `canvas`: a copy of `frame`, or grey when there is none (the
// sim source's, or a device frame show() found not to be the camera's size and type).
void compose(cv::Mat& canvas, const cv::Mat* frame, const CameraConfig& config, const Overlay& o) {
  const cv::Size size(config.camera.width, config.camera.height);
  if (frame != nullptr)
    frame->copyTo(canvas);
  else
    canvas.create(size, CV_8UC3), canvas.setTo(cv::Scalar(40, 40, 40));
  draw_overlay(canvas, config.camera, config.desired, o);
}
}  // namespace

void CameraFaceDetectorNode::show(const FaceMeasurement& m, std::int64_t stamp_ns) {
  // An image is due once a period has passed since the last (by capture time: in lockstep, the
  // same frames every run).
  const bool image_due = images_ != nullptr && stamp_ns >= next_image_ns_;
  // Drained every frame, drawn or not: the queue never fills.
  msg::TrackingCommand c;
  while (commands_ != nullptr && commands_->pop(c)) last_command_ = c;
  // In real time the image alone is drawn by the encoder, off this thread: the loop hands it the
  // overlay's numbers (and a device's frame), so the frame's cost is a copy at most.
  const bool draw_here = config_.view || video_.isOpened() || (image_due && ctx_.lockstep());
  if (!draw_here && !image_due) return;
  const cv::Mat* frame = source_->frame();
  if (frame != nullptr && (frame->empty() || frame->size() != cv::Size(config_.camera.width, config_.camera.height) ||
                           frame->type() != CV_8UC3))
    frame = nullptr;
  overlay_.detected = m.detected;
  overlay_.box = {m.left, m.top, m.width, m.height, m.confidence};
  overlay_.si = last_command_.si();
  overlay_.mode = runtime::controller_mode_name(static_cast<int>(last_command_.mode()));  // short: no allocation
  overlay_.v = last_command_.v(), overlay_.w = last_command_.w(), overlay_.w_t = last_command_.w_t();
  if (draw_here) {
    compose(canvas_, frame, config_, overlay_);
    if (video_.isOpened()) video_.write(canvas_);
    if (config_.view) {
      std::lock_guard<std::mutex> lock(view_mutex_);
      canvas_.copyTo(view_frame_);
      ++view_seq_;
    }
  }
  if (image_due) {
    // On the rate's own beat (frames come at the camera's), unless a period or more was missed.
    next_image_ns_ =
        next_image_ns_ + image_period_ns_ > stamp_ns ? next_image_ns_ + image_period_ns_ : stamp_ns + image_period_ns_;
    if (ctx_.lockstep())
      publish_image(canvas_, stamp_ns);
    else
      offer_image(draw_here ? &canvas_ : frame, draw_here, stamp_ns);
  }
}

void CameraFaceDetectorNode::offer_image(const cv::Mat* frame, bool drawn, std::int64_t stamp_ns) {
  {
    // Into the slot the encoder has not taken yet, if any: the newest frame wins. The slot keeps
    // its buffer, so after the first frame this allocates nothing.
    std::lock_guard<std::mutex> lock(image_mutex_);
    image_slot_.has_frame = frame != nullptr;
    if (frame != nullptr) frame->copyTo(image_slot_.frame);
    image_slot_.drawn = drawn;
    image_slot_.overlay = overlay_;
    image_slot_.stamp_ns = stamp_ns;
    image_ready_ = true;
  }
  image_cv_.notify_one();
}

void CameraFaceDetectorNode::encode_images() {
  // The operator's view yields to control: any of the robot's threads preempts an idle-policy
  // thread at once on waking, so a composed process's controller never waits behind an encode
  // (measured: capture -> TrackingCommand p99 1.7x on 2 cores at normal priority; batch at nice
  // 10 still waited for the scheduler's next pick). Any user may take this policy.
  const sched_param idle{};
  if (pthread_setschedparam(pthread_self(), SCHED_IDLE, &idle) != 0)
    log_->warn("camera_image: the encoder keeps its priority (SCHED_IDLE refused)");
  // Nothing may escape this thread; an image that cannot be made is a warning, never a stop.
  while (true) {
    {
      std::unique_lock<std::mutex> lock(image_mutex_);
      image_cv_.wait(lock, [this] { return image_ready_ || image_stop_; });
      if (!image_ready_) return;  // stopping, and nothing left
      std::swap(image_slot_, image_work_);
      image_ready_ = false;
    }
    try {
      ImageJob& job = image_work_;
      if (!job.drawn) {
        if (job.has_frame)
          draw_overlay(job.frame, config_.camera, config_.desired, job.overlay);  // on the encoder's own copy
        else
          compose(job.frame, nullptr, config_, job.overlay);
      }
      publish_image(job.frame, job.stamp_ns);
    } catch (const std::exception& e) {
      warn_throttled(image_throttle_, "camera_image not published: {}", e.what());
    }
  }
}

void CameraFaceDetectorNode::publish_image(const cv::Mat& frame, std::int64_t stamp_ns) {
  if (!cv::imencode(".jpg", frame, jpeg_, {cv::IMWRITE_JPEG_QUALITY, config_.image_quality})) {
    warn_throttled(image_throttle_, "camera_image: the frame did not encode as JPEG");
    return;
  }
  image_msg_.timestamp().sec(static_cast<std::uint32_t>(stamp_ns / 1000000000));
  image_msg_.timestamp().nsec(static_cast<std::uint32_t>(stamp_ns % 1000000000));
  image_msg_.data().assign(jpeg_.begin(), jpeg_.end());
  images_->publish(image_msg_);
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

namespace {
constexpr std::chrono::seconds kDeviceAllowance{3};  // the longest a capture or a reopen may block
}  // namespace

void CameraFaceDetectorNode::take_frame(std::uint32_t seq, std::int64_t stamp_ns, std::int64_t run_time_ns,
                                        const model::RobotPose& pose) {
  // Ground truth exists only where the person is simulated (sim and render sources).
  if (source_->needs_pose()) persons_.publish(to_msg(truth_.person(run_time_ns), stamp_ns, seq));

  // A device source may block in observe(): a capture, or reopening a camera that went away
  // (OpenCV probes its backends). That is no hang: the heartbeat counts ahead for it.
  if (!source_->needs_pose()) beat_ahead(kDeviceAllowance);
  FaceMeasurement m = source_->observe(run_time_ns, pose);
  if (!source_->needs_pose()) {
    const std::string& error = source_->error();
    if (!error.empty()) {
      // Into ComponentStatus once per new error; repeats go to the throttled warning only.
      set_device_fault(error);
      warn_throttled(fault_throttle_, "{}; publishing no face", error);
    } else {
      clear_device_fault();
    }
  }
  const std::uint64_t skipped = source_->skipped();
  if (skipped != device_errors_.load())
    warn_throttled(skip_throttle_, "frame {} skipped ({} so far): {}", seq, skipped, source_->skip_reason());
  device_errors_.store(skipped);
  const double t = static_cast<double>(run_time_ns) * 1e-9;
  if (config_.occlusion_start >= 0.0 && t >= config_.occlusion_start &&
      t < config_.occlusion_start + config_.occlusion_duration)
    m = FaceMeasurement{};
  observations_.publish(to_msg(m, stamp_ns, seq));
  show(m, stamp_ns);
}

void CameraFaceDetectorNode::run() {
  // Real time: the encoder runs while the loop does, and ends with it (the last image offered
  // still goes out).
  struct Encoder {
    CameraFaceDetectorNode& node;
    std::thread thread;
    ~Encoder() {
      if (!thread.joinable()) return;
      {
        std::lock_guard<std::mutex> lock(node.image_mutex_);
        node.image_stop_ = true;
      }
      node.image_cv_.notify_one();
      thread.join();
    }
  } encoder{*this, images_ != nullptr && !ctx_.lockstep() ? std::thread([this] { encode_images(); }) : std::thread()};
  if (ctx_.lockstep()) {
    const std::uint32_t delay = config_.delay_frames();
    std::uint32_t k = 0;
    while (!stopping() && k < ctx_.frames) {
      msg::RobotState st;
      while (states_.pop(st)) {
        ++samples_in_;
        if (k > 0 && st.seq() + 1 == k) {
          // The driver re-sent the state of the frame already taken: re-send that frame.
          persons_.resend();
          observations_.resend();
          continue;
        }
        state_history_.push(st);
      }
      // Frame k is delivered at t_k; it was captured `delay` frames earlier (never before t = 0).
      if (state_history_.find(ctx_.stamp_of(k)) == nullptr) {
        idle();
        continue;
      }
      const std::uint32_t captured = k >= delay ? k - delay : 0;
      const msg::RobotState* s = state_history_.find(ctx_.stamp_of(captured));
      if (s == nullptr) throw std::runtime_error("camera delay longer than the pose history");
      take_frame(k, ctx_.stamp_of(captured), ctx_.stamp_of(captured), pose_of(*s));
      ++k;
      progress();
    }
    return;
  }
  const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / config_.rate));
  const auto start = std::chrono::steady_clock::now();
  // The person moves on the run's clock, shared with a predecessor this process restarts.
  const std::int64_t start_ns = ctx_.start_ns != 0 ? ctx_.start_ns : runtime::system_now_ns();
  auto next = start;
  std::uint32_t k = 0;
  while (!stopping()) {
    const auto now = std::chrono::steady_clock::now();
    if (now < next) {
      wait_for_input(next - now);
      continue;
    }
    next = next + period > now ? next + period : now + period;  // after a stall, one frame: no burst
    msg::RobotState st;
    while (states_.pop(st)) {
      ++samples_in_;
      state_history_.push(st);
    }
    const msg::RobotState* s = state_history_.latest();
    if (s == nullptr && source_->needs_pose()) continue;  // no pose yet: a sim camera cannot render
    const std::int64_t stamp = runtime::system_now_ns();
    take_frame(k++, stamp, stamp - start_ns, s != nullptr ? pose_of(*s) : model::RobotPose{});
  }
}

}  // namespace facetrack::camera_face_detector

#include "facetrack/app/deployment.h"

#include <opencv2/core/persistence.hpp>
#include <opencv2/core/utils/logger.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "facetrack/base_tilt_driver/node.h"
#include "facetrack/quantizer_robust_law/node.h"
#include "facetrack/runtime/config_reader.h"
#include "facetrack/tracking_controller/node.h"
#include "facetrack/runtime/topics.h"

namespace facetrack::app {

using config::ConfigNode;
using config::positive;
using config::non_negative;
using config::in_range;

namespace {

Eigen::Vector3d vec(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }
std::array<double, 3> arr(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// f_x, f_y, c_x, c_y (and the image size, when present) from an OpenCV calibration file, such as
// the one calibrateCamera's sample writes: camera_matrix is the 3x3 K.
void read_calibration(ConfigNode& n, const std::string& path, camera_face_detector::CameraModel& c) {
  cv::FileStorage fs;
  if (std::filesystem::is_regular_file(path)) {
    // OpenCV logs its own parse errors; the one-line error below is ours.
    const auto level = cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    try {
      fs.open(path, cv::FileStorage::READ);
    } catch (const cv::Exception&) {
    }
    cv::utils::logging::setLogLevel(level);
  }
  if (!fs.isOpened()) n.fail("calibration", "cannot read the OpenCV calibration file " + path);
  cv::Mat k;
  fs["camera_matrix"] >> k;
  if (k.rows != 3 || k.cols != 3) n.fail("calibration", path + " has no 3x3 camera_matrix");
  k.convertTo(k, CV_64F);
  if (!(k.at<double>(0, 0) > 0 && k.at<double>(1, 1) > 0))
    n.fail("calibration", path + ": camera_matrix needs f_x, f_y > 0");
  int w = 0, h = 0;
  if (!fs["image_width"].empty()) fs["image_width"] >> w;
  if (!fs["image_height"].empty()) fs["image_height"] >> h;
  if (w > 0 && h > 0) c.width = w, c.height = h;
  c.intrinsics.fx = k.at<double>(0, 0);
  c.intrinsics.fy = k.at<double>(1, 1);
  c.cx = k.at<double>(0, 2);
  c.cy = k.at<double>(1, 2);
}

camera_face_detector::CameraModel load_camera_model(ConfigNode n) {
  camera_face_detector::CameraModel c;
  const std::string calibration = n.string("calibration", "");
  if (!calibration.empty()) {
    const std::filesystem::path p = std::filesystem::path(calibration).is_absolute()
                                        ? std::filesystem::path(calibration)
                                        : std::filesystem::path(n.file_of("calibration")).parent_path() / calibration;
    read_calibration(n, p.string(), c);
    // The calibration file decides; the same values in the config as well would be ambiguous.
    for (const char* key : {"fx", "fy", "cx", "cy", "width", "height"}) {
      if (n.has(key)) n.fail(key, "is set by the calibration file " + p.string() + "; remove it");
      n.number(key, 0.0);  // null (unset by an extends: file) is read as absent
    }
    c.intrinsics.face_width = n.number("face_width", c.intrinsics.face_width, positive());
    return c;
  }
  c.width = static_cast<int>(n.integer("width", c.width, positive()));
  c.height = static_cast<int>(n.integer("height", c.height, positive()));
  c.intrinsics.fx = n.number("fx", c.intrinsics.fx, positive());
  c.intrinsics.fy = n.number("fy", c.intrinsics.fy, positive());
  c.cx = n.number("cx", c.width / 2.0, in_range(0.0, c.width));
  c.cy = n.number("cy", c.height / 2.0, in_range(0.0, c.height));
  c.intrinsics.face_width = n.number("face_width", c.intrinsics.face_width, positive());
  return c;
}

struct Geometry {
  model::RobotGeometry robot;
  double wheel_base = 0.40;
};

Geometry load_geometry(ConfigNode n) {
  Geometry g;
  g.wheel_base = n.number("wheel_base", g.wheel_base, positive());
  g.robot.tilt_axis_height = n.number("tilt_axis_height", g.robot.tilt_axis_height, non_negative());
  g.robot.camera_offset = n.number("camera_offset", g.robot.camera_offset, in_range(-1.0, 1.0));
  return g;
}

camera_face_detector::CameraConfig load_camera(ConfigNode n,
                                               const camera_face_detector::CameraModel& model,
                                               const Geometry& g) {
  camera_face_detector::CameraConfig c;
  c.camera = model;
  c.geometry = g.robot;
  c.source = n.choice("source", c.source, {"sim", "render", "camera", "video", "image"});
  c.input = n.string("input", c.source == "camera" ? "0" : "");
  if ((c.source == "video" || c.source == "image") && c.input.empty())
    n.fail("input", "source " + c.source + " needs input: the file to read");
  ConfigNode det = n.child("detector");
  c.detector.kind = det.choice("kind", c.detector.kind, {"blazeface", "haar", "lbp"});
  const char* env = std::getenv("FACETRACK_DATA");
  c.detector.data_dir = det.string("data_dir", env ? env : ".cache/data");
  c.detector.model_front = det.string("model_front", c.detector.model_front);
  c.detector.model_back = det.string("model_back", c.detector.model_back);
  c.detector.cascade = det.string("cascade", c.detector.cascade);
  ConfigNode tr = det.child("tracker");
  c.detector.tracker.redetect_every = static_cast<int>(tr.integer("redetect_every", c.detector.tracker.redetect_every, in_range(1, 1000)));
  c.detector.tracker.roi_scale = tr.number("roi_scale", c.detector.tracker.roi_scale, in_range(1.0, 10.0));
  c.detector.tracker.stickiness = tr.number("stickiness", c.detector.tracker.stickiness, non_negative());
  const std::string pick = tr.choice("first_pick", "confident", {"confident", "largest", "central"});
  c.detector.tracker.first_pick = pick == "largest" ? camera_face_detector::FirstPick::Largest
                                  : pick == "central" ? camera_face_detector::FirstPick::Central
                                                      : camera_face_detector::FirstPick::Confident;
  c.detector.tracker.min_confidence = tr.number("min_confidence", c.detector.tracker.min_confidence, in_range(0.0, 1.0));
  c.detector.tracker.measurement_noise = tr.number("measurement_noise", c.detector.tracker.measurement_noise, positive());
  c.detector.tracker.process_noise = tr.number("process_noise", c.detector.tracker.process_noise, positive());
  c.detector.tracker.flow = tr.boolean("flow", c.detector.tracker.flow);
  c.detector.tracker.flow_face_width = tr.number("flow_face_width", c.detector.tracker.flow_face_width, in_range(16.0, 400.0));
  c.detector.tracker.flow_max_error = tr.number("flow_max_error", c.detector.tracker.flow_max_error, positive());
  ConfigNode rn = n.child("render");
  auto data_file = [&](const std::string& f) {
    return f.empty() || std::filesystem::path(f).is_absolute() ? f : c.detector.data_dir + "/" + f;
  };
  c.render.background = data_file(rn.string("background", "messi5.jpg"));
  c.render.face = data_file(rn.string("face", "astronaut.png"));
  const auto fb = rn.vector3("face_box_left_top_width", {c.render.face_left, c.render.face_top, c.render.face_width}, non_negative());
  c.render.face_left = fb[0], c.render.face_top = fb[1], c.render.face_width = fb[2];
  c.render.face_height = rn.number("face_box_height", c.render.face_height, positive());
  c.view = n.boolean("view", false);
  c.record_video = n.string("record_video", "");
  c.render.face_camera = rn.choice("facing", "camera", {"camera", "heading"}) == "camera";
  const auto bc = rn.rows("background_crop", 4);
  if (bc.size() > 1) rn.fail("background_crop", "must be one row [x, y, w, h]");
  if (bc.size() == 1)
    c.render.background_crop = {static_cast<int>(bc[0][0]), static_cast<int>(bc[0][1]), static_cast<int>(bc[0][2]),
                                static_cast<int>(bc[0][3])};
  c.render.noise = rn.number("noise", c.render.noise, non_negative());
  c.render.blur = rn.number("blur", c.render.blur, non_negative());
  c.render.brightness = rn.number("brightness", c.render.brightness, in_range(0.05, 4.0));
  c.rate = n.number("rate", c.rate, in_range(1.0, 1000.0));
  c.pixel_noise = n.number("pixel_noise", c.pixel_noise, non_negative());
  c.seed = static_cast<std::uint64_t>(n.integer("seed", 1, non_negative()));
  ConfigNode p = n.child("person");
  const std::string motion = p.choice("motion", "static", {"static", "circle", "waypoints"});
  c.person.motion = motion == "circle"      ? camera_face_detector::PersonMotion::Circle
                    : motion == "waypoints" ? camera_face_detector::PersonMotion::Waypoints
                                            : camera_face_detector::PersonMotion::Static;
  for (const auto& row : p.rows("waypoints", 4)) {
    if (!c.person.waypoints.empty() && !(row[0] > c.person.waypoints.back().t))
      p.fail("waypoints", "times must increase");
    c.person.waypoints.push_back({row[0], row[1], row[2], row[3]});
  }
  if (c.person.motion == camera_face_detector::PersonMotion::Waypoints && c.person.waypoints.empty())
    p.fail("waypoints", "motion waypoints needs at least one waypoint [t, x, y, z]");
  c.person.start = vec(p.vector3("start", arr(c.person.start)));
  c.person.speed = p.number("speed", c.person.speed, non_negative());
  c.person.turn_per_step = p.number("turn_per_step", c.person.turn_per_step, in_range(-M_PI, M_PI));
  c.person.step_period = p.number("step_period", c.person.step_period, positive());
  const double delay = n.number("delay", 0.0, in_range(0.0, 2.0));
  c.delay_frames = static_cast<std::uint32_t>(std::llround(delay * c.rate));
  c.occlusion_start = n.number("occlusion_start", c.occlusion_start);
  c.occlusion_duration = n.number("occlusion_duration", c.occlusion_duration, non_negative());
  return c;
}

tracking_controller::TrackingControllerConfig load_controller(
    ConfigNode n, const camera_face_detector::CameraModel& model, const Geometry& g,
    const quantizer_robust_law::QuantizerConfig& quantizer, double camera_rate, bool& interpolate) {
  tracking_controller::TrackingControllerConfig c;
  c.model.intrinsics = model.intrinsics;
  c.model.camera_offset = g.robot.camera_offset;
  c.geometry = g.robot;
  c.period = 1.0 / camera_rate;
  c.desired = vec(n.vector3("desired", arr(c.desired)));
  if (!(c.desired.z() > 0.0)) n.fail("desired", "the desired face width d_x (third value) must be > 0");
  c.rho = vec(n.vector3("rho", arr(c.rho), positive()));
  c.beta = vec(n.vector3("beta", arr(c.beta), positive()));
  const std::string vs = n.choice("velocity_source", "zero", {"zero", "estimate", "truth"});
  c.velocity_source = vs == "truth"      ? tracking_controller::VelocitySource::Truth
                      : vs == "estimate" ? tracking_controller::VelocitySource::Estimate
                                         : tracking_controller::VelocitySource::Zero;
  c.si_threshold = n.number("si_threshold", c.si_threshold, non_negative());
  c.si_hysteresis = n.number("si_hysteresis", c.si_hysteresis, non_negative());
  interpolate = n.boolean("interpolate_capture_time", true);

  ConfigNode l = n.child("limits");
  c.limits.v_max = l.number("v_max", c.limits.v_max, positive());
  c.limits.w_max = l.number("w_max", c.limits.w_max, positive());
  c.limits.w_t_max = l.number("w_t_max", 0.9, positive());
  c.limits.tilt_min = l.number("tilt_min", c.limits.tilt_min, in_range(-M_PI / 2, 0.0));
  c.limits.tilt_max = l.number("tilt_max", c.limits.tilt_max, in_range(0.0, M_PI / 2));
  c.limits.accel = vec(l.vector3("accel", arr(c.limits.accel), positive()));
  c.limits.wheel_base = g.wheel_base;
  // One quantization step of headroom below the device limits, so the robust law (18) can always
  // move a saturated command by a step.
  c.limits.wheel_speed_max = quantizer.wheel_speed_max - quantizer.wheel_step;
  if (c.limits.v_max > c.limits.wheel_speed_max)
    l.fail("v_max", "must be <= quantizer_robust_law.wheel_speed_max - wheel_step (" +
                        std::to_string(c.limits.wheel_speed_max) + ")");
  if (c.limits.w_t_max > quantizer.tilt_rate_max - quantizer.tilt_step)
    l.fail("w_t_max", "must be <= quantizer_robust_law.tilt_rate_max - tilt_step (" +
                          std::to_string(quantizer.tilt_rate_max - quantizer.tilt_step) + ")");

  ConfigNode p = n.child("pid");
  c.pid.kp = vec(p.vector3("kp", arr(c.pid.kp), non_negative()));
  c.pid.ki = vec(p.vector3("ki", arr(c.pid.ki), non_negative()));
  c.pid.kd = vec(p.vector3("kd", arr(c.pid.kd), non_negative()));
  c.pid.integral_limit = p.number("integral_limit", c.pid.integral_limit, positive());

  ConfigNode lf = n.child("lost_face");
  c.lost.hold_time = lf.number("hold_time", c.lost.hold_time, non_negative());
  c.lost.search_time = lf.number("search_time", c.lost.search_time, non_negative());
  c.lost.search_w = lf.number("search_w", c.lost.search_w, non_negative());
  c.lost.search_w_t = lf.number("search_w_t", c.lost.search_w_t, non_negative());

  ConfigNode e = n.child("estimator");
  c.estimator.process_noise = e.number("process_noise", c.estimator.process_noise, positive());
  c.estimator.pixel_noise = e.number("pixel_noise", c.estimator.pixel_noise, positive());
  c.estimator.max_gap = e.number("max_gap", c.estimator.max_gap, positive());
  return c;
}

quantizer_robust_law::QuantizerConfig load_quantizer(ConfigNode n, const Geometry& g,
                                                     const base_tilt_driver::DriverConfig& driver) {
  quantizer_robust_law::QuantizerConfig c;
  c.wheel_base = g.wheel_base;
  const std::string mode = n.choice("mode", "robust", {"none", "round", "robust"});
  c.mode = mode == "none"    ? quantizer_robust_law::QuantizationMode::None
           : mode == "round" ? quantizer_robust_law::QuantizationMode::Round
                             : quantizer_robust_law::QuantizationMode::Robust;
  const std::string cond = n.choice("robust_condition", "each_term", {"each_term", "total"});
  c.condition = cond == "total" ? quantizer_robust_law::RobustCondition::Total
                                : quantizer_robust_law::RobustCondition::EachTerm;
  c.deadband = n.number("deadband", c.deadband, non_negative());
  // ε is the device's step: a real base or tilt sets it, and a hand-set value beside one is refused.
  if (driver.base != "sim" && n.has("wheel_step"))
    n.fail("wheel_step", "is set by the " + driver.base + " base (" + std::to_string(driver.wheel_step) + " m/s); remove it");
  if (driver.tilt != "sim" && n.has("tilt_step"))
    n.fail("tilt_step", "is set by the " + driver.tilt + " tilt (" + std::to_string(driver.tilt_step) + " rad/s); remove it");
  c.wheel_step = n.number("wheel_step", driver.wheel_step, positive());
  c.tilt_step = n.number("tilt_step", driver.tilt_step, positive());
  c.wheel_speed_max = n.number("wheel_speed_max", c.wheel_speed_max, positive());
  c.tilt_rate_max = n.number("tilt_rate_max", c.tilt_rate_max, positive());
  if (c.wheel_step > c.wheel_speed_max) n.fail("wheel_step", "must not exceed wheel_speed_max");
  if (c.tilt_step > c.tilt_rate_max) n.fail("tilt_step", "must not exceed tilt_rate_max");
  return c;
}

base_tilt_driver::DriverConfig load_driver(ConfigNode n, const Geometry& g) {
  base_tilt_driver::DriverConfig c;
  c.wheel_base = g.wheel_base;
  c.base = n.choice("base", c.base, {"sim", "create2"});
  c.tilt = n.choice("tilt", c.tilt, {"sim", "dynamixel"});
  c.rate = n.number("rate", c.rate, in_range(1.0, 1000.0));
  c.command_timeout = n.number("command_timeout", c.command_timeout, positive());
  c.reconnect_period = n.number("reconnect_period", c.reconnect_period, positive());
  ConfigNode s = n.child("sim");
  const auto pose = s.vector3("pose", {0.0, 0.0, 0.0});
  c.initial_pose.z = pose[0];
  c.initial_pose.x = pose[1];
  c.initial_pose.theta = pose[2];
  c.initial_pose.phi = s.number("tilt", 0.0, in_range(-M_PI / 2, M_PI / 2));
  ConfigNode b = n.child("create2");
  c.create2.port = b.string("port", c.create2.port);
  c.create2.baud = static_cast<int>(b.integer("baud", c.create2.baud, positive()));
  c.create2.full_mode = b.boolean("full_mode", c.create2.full_mode);
  const bool effective = b.boolean("effective_steps", false);
  c.create2.wheel_base = g.wheel_base;
  ConfigNode t = n.child("dynamixel");
  c.dynamixel.port = t.string("port", c.dynamixel.port);
  c.dynamixel.baud = static_cast<int>(t.integer("baud", c.dynamixel.baud, positive()));
  c.dynamixel.id = static_cast<int>(t.integer("id", c.dynamixel.id, in_range(0, 252)));
  c.dynamixel.zero_offset = t.number("zero_offset", c.dynamixel.zero_offset);
  c.dynamixel.watchdog_ms = static_cast<int>(t.integer("watchdog_ms", c.dynamixel.watchdog_ms, in_range(20, 2540)));
  if (c.base == "create2") c.wheel_step = effective ? base_tilt_driver::kCreate2EffectiveStep : base_tilt_driver::kCreate2CommandStep;
  if (c.tilt == "dynamixel") c.tilt_step = base_tilt_driver::DynamixelTilt::step();
  return c;
}

}  // namespace

Deployment load_deployment(const std::string& file, const std::vector<std::string>& overrides) {
  ConfigNode root = ConfigNode::load(file, overrides);
  Deployment d;
  d.file = file;
  d.overrides = overrides;
  d.robot = root.required_string("robot");
  if (!runtime::valid_robot_name(d.robot))
    root.fail("robot", "must be 1 to 32 letters, digits or '_', got '" + d.robot + "'");
  // Fast DDS maps a domain to UDP ports 7400 + 250 * domain: above 232 they pass 65535.
  d.domain = static_cast<int>(root.required_integer("domain", in_range(0, 232)));

  ConfigNode dds = root.child("dds", true);
  const std::string profile = dds.required_string("profile");
  const std::filesystem::path base = std::filesystem::path(dds.file_of("profile")).parent_path();
  std::filesystem::path profile_path = std::filesystem::path(profile).is_absolute()
                                           ? std::filesystem::path(profile)
                                           : base / profile;
  if (!std::filesystem::is_regular_file(profile_path))
    dds.fail("profile", "file not found: " + profile_path.string());
  d.profile_file = std::filesystem::absolute(profile_path).lexically_normal().string();
  d.profile_name = dds.string("participant_profile", d.profile_name);

  const std::string clock = root.choice("clock", "realtime", {"lockstep", "realtime"});
  d.clock = clock == "lockstep" ? runtime::ClockMode::Lockstep : runtime::ClockMode::Realtime;
  d.duration = root.number("duration", d.duration, positive());
  d.run_root = root.string("run_root", d.run_root);
  d.stall_timeout = root.number("stall_timeout", d.stall_timeout, positive());

  const camera_face_detector::CameraModel cam = load_camera_model(root.child("camera"));
  const Geometry geo = load_geometry(root.child("geometry"));

  ConfigNode comps = root.child("components", true);
  d.camera = load_camera(comps.child("camera_face_detector", true), cam, geo);
  ConfigNode controller = comps.child("tracking_controller", true);
  ConfigNode driver = comps.child("base_tilt_driver", true);
  d.driver = load_driver(driver, geo);
  d.quantizer = load_quantizer(comps.child("quantizer_robust_law", true), geo, d.driver);
  d.camera.desired = d.controller.desired;  // the overlay draws the controller's X_f
  d.driver.wheel_step = d.quantizer.wheel_step;
  d.driver.tilt_step = d.quantizer.tilt_step;
  if (d.clock == runtime::ClockMode::Lockstep && (d.driver.base != "sim" || d.driver.tilt != "sim"))
    driver.fail(d.driver.base != "sim" ? "base" : "tilt", "real hardware runs in real time: set clock: realtime");
  d.controller = load_controller(controller, cam, geo, d.quantizer, d.camera.rate, d.interpolate_capture_time);
  root.finish();
  return d;
}

const std::vector<ComponentEntry>& registry() {
  static const std::vector<ComponentEntry> entries{
      {"base_tilt_driver",
       [](const Deployment& d, const runtime::RunContext& ctx) -> std::unique_ptr<runtime::Component> {
         return std::make_unique<base_tilt_driver::BaseTiltDriverNode>(ctx, d.driver);
       }},
      {"quantizer_robust_law",
       [](const Deployment& d, const runtime::RunContext& ctx) -> std::unique_ptr<runtime::Component> {
         return std::make_unique<quantizer_robust_law::QuantizerNode>(ctx, d.quantizer);
       }},
      {"tracking_controller",
       [](const Deployment& d, const runtime::RunContext& ctx) -> std::unique_ptr<runtime::Component> {
         return std::make_unique<tracking_controller::TrackingControllerNode>(ctx, d.controller,
                                                                             d.interpolate_capture_time);
       }},
      {"camera_face_detector",
       [](const Deployment& d, const runtime::RunContext& ctx) -> std::unique_ptr<runtime::Component> {
         return std::make_unique<camera_face_detector::CameraFaceDetectorNode>(ctx, d.camera);
       }},
  };
  return entries;
}

std::string component_list() {
  std::string list;
  for (const auto& e : registry()) list += (list.empty() ? "" : ", ") + e.name;
  return list;
}

runtime::RunContext Deployment::context(const std::string& run_dir) const {
  runtime::RunContext ctx;
  ctx.dds.domain = domain;
  ctx.dds.profile_file = profile_file;
  ctx.dds.profile_name = profile_name;
  ctx.dds.robot = robot;
  ctx.dds.lockstep = clock == runtime::ClockMode::Lockstep;
  ctx.run_dir = run_dir;
  ctx.clock = clock;
  ctx.period_ns = static_cast<std::int64_t>(std::llround(1e9 / camera.rate));
  ctx.frames = static_cast<std::uint32_t>(std::llround(duration * camera.rate));
  ctx.stall_timeout = stall_timeout;
  return ctx;
}

}  // namespace facetrack::app

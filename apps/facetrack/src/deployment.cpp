#include "facetrack/app/deployment.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "facetrack/base_tilt_driver/node.h"
#include "facetrack/camera_face_detector/node.h"
#include "facetrack/quantizer_robust_law/node.h"
#include "facetrack/runtime/config_reader.h"
#include "facetrack/runtime/topics.h"
#include "facetrack/tracking_controller/node.h"

namespace facetrack::app {

namespace {
std::string text(double v) { return config::exact_number(v); }
}  // namespace

void derive_shared_facts(Deployment& d, const ConfigSite& site) {
  const std::string q = "components.quantizer_robust_law", drv = "components.base_tilt_driver",
                    lim = "components.tracking_controller.limits";
  auto& c = d.controller;
  // The camera and the body.
  d.camera_component.camera = d.camera;
  d.camera_component.geometry = d.geometry.robot;
  d.camera_component.desired = c.desired;  // the overlay draws the controller's X_f
  c.model.intrinsics = d.camera.intrinsics;
  c.model.camera_offset = d.geometry.robot.camera_offset;
  c.geometry = d.geometry.robot;
  c.period = 1.0 / d.camera_component.rate;
  c.image.width = d.camera.width, c.image.height = d.camera.height;
  c.image.cx = d.camera.cx, c.image.cy = d.camera.cy;
  // The wheel base and the tilt range.
  c.limits.wheel_base = d.geometry.wheel_base;
  d.quantizer.wheel_base = d.geometry.wheel_base;
  d.driver.context.wheel_base = d.geometry.wheel_base;
  d.driver.context.tilt_min = c.limits.tilt_min;
  d.driver.context.tilt_max = c.limits.tilt_max;
  // ε is the device's step: a real base or tilt sets it, and a different hand-set value is refused.
  const base_tilt_driver::DeviceLimits base = d.driver.base_limits(), tilt = d.driver.tilt_limits();
  struct DeviceStep {
    const char* key;
    double& step;
    double device_step;
    std::string device;  // "the create2 base"
    const char* unit;
  };
  for (DeviceStep s : {DeviceStep{"wheel_step", d.quantizer.wheel_step, base.step, d.driver.base + " base", "m/s"},
                       DeviceStep{"tilt_step", d.quantizer.tilt_step, tilt.step, d.driver.tilt + " tilt", "rad/s"}}) {
    if (!(s.device_step > 0.0)) continue;  // the sim takes any value: the key decides
    if (site.present(q, s.key) && s.step != s.device_step)
      site.fail(q, s.key, "is set by the " + s.device + " (" + text(s.device_step) + " " + s.unit + "); remove it");
    s.step = s.device_step;
  }
  if (d.quantizer.wheel_step > d.quantizer.wheel_speed_max)
    site.fail(q, "wheel_step", "must not exceed wheel_speed_max");
  if (d.quantizer.tilt_step > d.quantizer.tilt_rate_max) site.fail(q, "tilt_step", "must not exceed tilt_rate_max");
  if (d.clock == runtime::ClockMode::Lockstep && (d.driver.base != "sim" || d.driver.tilt != "sim"))
    site.fail(drv, d.driver.base != "sim" ? "base" : "tilt", "real hardware runs in real time: set clock: realtime");
  // The driver refuses a command beyond the device's limits, so the quantizer never sends one: its
  // limits are the lower of its own and the device's.
  d.quantizer.wheel_speed_max = std::min(d.quantizer.wheel_speed_max, base.max);
  d.quantizer.tilt_rate_max = std::min(d.quantizer.tilt_rate_max, tilt.max);
  d.driver.read_period = std::max(1.0 / d.driver.rate, 1.0 / d.camera_component.rate);
  d.driver.tilt_step = d.quantizer.tilt_step;
  // The driver never allows more than the device or the quantizer does.
  d.driver.max_wheel_speed = d.quantizer.wheel_speed_max;
  d.driver.max_tilt_rate = d.quantizer.tilt_rate_max;
  // One quantization step of headroom below the quantizer's limits, so the robust law (18) can
  // always move a saturated command by a step.
  c.limits.wheel_speed_max = d.quantizer.wheel_speed_max - d.quantizer.wheel_step;
  if (c.limits.v_max > c.limits.wheel_speed_max)
    site.fail(lim, "v_max",
              "must be <= quantizer_robust_law.wheel_speed_max - wheel_step (" +
                  std::to_string(c.limits.wheel_speed_max) + ")");
  if (c.limits.w_t_max > d.quantizer.tilt_rate_max - d.quantizer.tilt_step)
    site.fail(lim, "w_t_max",
              "must be <= quantizer_robust_law.tilt_rate_max - tilt_step (" +
                  std::to_string(d.quantizer.tilt_rate_max - d.quantizer.tilt_step) + ")");
}

Deployment load_deployment(const std::string& file, const std::vector<std::string>& overrides) {
  config::ConfigNode root = config::ConfigNode::load(file, overrides);
  Deployment d;
  d.file = file;
  d.overrides = overrides;
  config::FieldReader reader(root);
  declare(reader, d);
  // The map at a dotted path. Each step is a fresh ConfigNode: yaml-cpp nodes are references, and
  // assigning one to a reused handle would overwrite the node it points at.
  std::function<config::ConfigNode(config::ConfigNode, const std::string&)> section =
      [&section](config::ConfigNode n, const std::string& path) {
        if (path.empty()) return n;
        const auto dot = path.find('.');
        return section(n.child(path.substr(0, dot)), dot == std::string::npos ? "" : path.substr(dot + 1));
      };
  ConfigSite site;
  site.present = [&](const std::string& path, const char* key) { return section(root, path).has(key); };
  site.fail = [&](const std::string& path, const char* key, const std::string& rule) {
    section(root, path).fail(key, rule);
  };
  derive_shared_facts(d, site);
  root.finish();
  return d;
}

void print_deployment(std::ostream& out, const Deployment& d) {
  Deployment copy = d;
  config::FieldPrinter printer(out);
  declare(printer, copy);
}

namespace {

// Builds component Node from its config in the deployment.
template <class Node, auto Config>
runtime::ComponentPtr make(const Deployment& d, const runtime::RunContext& ctx) {
  return runtime::make_component<Node>(ctx, d.*Config);
}

}  // namespace

const std::vector<ComponentEntry>& registry() {
  static const std::vector<ComponentEntry> entries{
      {"base_tilt_driver", make<base_tilt_driver::BaseTiltDriverNode, &Deployment::driver>},
      {"quantizer_robust_law", make<quantizer_robust_law::QuantizerNode, &Deployment::quantizer>},
      {"tracking_controller", make<tracking_controller::TrackingControllerNode, &Deployment::controller>},
      {"camera_face_detector", make<camera_face_detector::CameraFaceDetectorNode, &Deployment::camera_component>},
  };
  return entries;
}

std::string component_list() {
  std::string list;
  for (const auto& e : registry()) list += (list.empty() ? "" : ", ") + e.name;
  return list;
}

const std::vector<std::string>& component_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& e : registry()) n.push_back(e.name);
    return n;
  }();
  return names;
}

runtime::RunContext Deployment::context(const std::string& run_dir) const {
  runtime::RunContext ctx;
  ctx.dds.domain = domain;
  ctx.dds.profile_file = profile_file;
  ctx.dds.profile_name = profile_name;
  ctx.dds.robot = robot;
  ctx.dds.command_deadline = command_deadline;
  ctx.dds.liveliness_lease = liveliness_lease;
  ctx.dds.shared_memory = shared_memory;
  if (secure != runtime::security::Mode::Off) ctx.dds.keystore = keystore;
  std::istringstream words(interfaces);
  for (std::string a; words >> a;) ctx.dds.interfaces.push_back(a);
  ctx.run_dir = run_dir;
  ctx.clock = clock;
  ctx.period_ns = static_cast<std::int64_t>(std::llround(1e9 / camera_component.rate));
  ctx.frames = static_cast<std::uint32_t>(std::llround(duration * camera_component.rate));
  // Room for the lockstep re-sends too (Component::resend_due).
  ctx.dds.lockstep_history = static_cast<std::uint32_t>(
      std::min<std::uint64_t>(std::uint64_t{ctx.frames} + 64, runtime::DdsSettings::kMaxLockstepHistory));
  // A lockstep run can be over in 2 s: a participant that missed another's first announcements
  // (a recorder's, on a busy machine) hears the next within half a second, not the profile's 3 s.
  if (clock == runtime::ClockMode::Lockstep) ctx.dds.announcement_period = 0.5;
  ctx.stall_timeout = stall_timeout;
  ctx.view_rate = bridge.rate;
  ctx.start_ns = static_cast<std::int64_t>(std::llround(start_time * 1e9));
  if (clock == runtime::ClockMode::Realtime && record_cap > 0.0) {
    // Each file keeps itself and one older generation: two shares per file of the folder. The
    // files: a sample log per topic, at most two receive logs per topic (its readers), and a
    // status log per component.
    const double files = static_cast<double>(3 * runtime::topic_table().size() + registry().size());
    ctx.record.max_file_bytes = static_cast<std::uint64_t>(record_cap * 1e6 / (2.0 * files));
  }
  return ctx;
}

}  // namespace facetrack::app

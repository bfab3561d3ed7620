#include "facetrack/app/deployment.h"

#include <cmath>
#include <filesystem>
#include <sstream>

#include "facetrack/base_tilt_driver/node.h"
#include "facetrack/camera_face_detector/node.h"
#include "facetrack/quantizer_robust_law/config.h"
#include "facetrack/quantizer_robust_law/node.h"
#include "facetrack/runtime/config_reader.h"
#include "facetrack/runtime/topics.h"
#include "facetrack/tracking_controller/config.h"
#include "facetrack/tracking_controller/node.h"

namespace facetrack::app {

using config::in_range;
using config::non_negative;
using config::positive;

void declare(config::Fields& f, Geometry& g) {
  f.field("wheel_base", g.wheel_base, "m", positive(), "D (Table I)");
  f.field("tilt_axis_height", g.robot.tilt_axis_height, "m", non_negative(), "above the floor");
  f.field("camera_offset", g.robot.camera_offset, "m", in_range(-1.0, 1.0),
          "δy: tilt axis to optical centre along the camera's up axis (not in Table I; measure it)");
}

namespace {
std::string text(double v) { return config::exact_number(v); }
}  // namespace

void declare(config::Fields& f, Deployment& d) {
  if (f.reading() && !f.present("robot")) f.fail("robot", "required key is missing");
  f.field("robot", d.robot, "", {}, "names every topic: facetrack/<robot>/...");
  if (f.reading() && !runtime::valid_robot_name(d.robot))
    f.fail("robot", "must be 1 to 32 letters, digits or '_', got '" + d.robot + "'");
  if (f.reading() && !f.present("domain")) f.fail("domain", "required key is missing");
  // Fast DDS maps a domain to UDP ports 7400 + 250 * domain: above 232 they pass 65535.
  f.field("domain", d.domain, "", in_range(0, 232), "the DDS domain id");
  f.section("dds", "the Fast DDS XML profile every participant uses", true, [&d](config::Fields& g) {
    if (g.reading() && !g.present("profile")) g.fail("profile", "required key is missing");
    g.field("profile", d.profile_file, "", {}, "relative to this file; the default profile is loopback only");
    if (g.reading()) {
      std::filesystem::path p = d.profile_file;
      if (p.is_relative()) p = std::filesystem::path(g.file_of("profile")).parent_path() / p;
      if (!std::filesystem::is_regular_file(p)) g.fail("profile", "file not found: " + p.string());
      d.profile_file = std::filesystem::absolute(p).lexically_normal().string();
    }
    g.field("participant_profile", d.profile_name, "", {}, "the participant profile in that file");
  });
  f.option("clock", d.clock, {{"lockstep", runtime::ClockMode::Lockstep}, {"realtime", runtime::ClockMode::Realtime}},
           "lockstep: deterministic, faster than real time | realtime: for hardware");
  f.field("duration", d.duration, "s", positive(), "of run time");
  f.field("run_root", d.run_root, "", {}, "run folders go under here (relative to the working directory)");
  f.field("stall_timeout", d.stall_timeout, "s", positive(),
          "of wall time a lockstep component waits for input before failing");
  f.section("camera", d.camera, "the one camera, shared by the detector and the controller");
  f.section("geometry", d.geometry, "the robot's body");
  f.section("components", "one section per component", true, [&d](config::Fields& c) {
    c.section("camera_face_detector", d.camera_component, "", true);
    c.section("tracking_controller", d.controller, "", true);
    c.section("quantizer_robust_law", d.quantizer, "", true);
    c.section("base_tilt_driver", d.driver, "", true);
  });
}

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
  if (d.clock == runtime::ClockMode::Lockstep && (d.driver.base != "sim" || d.driver.tilt != "sim"))
    site.fail(drv, d.driver.base != "sim" ? "base" : "tilt", "real hardware runs in real time: set clock: realtime");
  // The driver never allows more than the device or the quantizer does.
  d.driver.max_wheel_speed = std::min(base.max, d.quantizer.wheel_speed_max);
  d.driver.max_tilt_rate = std::min(tilt.max, d.quantizer.tilt_rate_max);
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

runtime::RunContext Deployment::context(const std::string& run_dir) const {
  runtime::RunContext ctx;
  ctx.dds.domain = domain;
  ctx.dds.profile_file = profile_file;
  ctx.dds.profile_name = profile_name;
  ctx.dds.robot = robot;
  ctx.run_dir = run_dir;
  ctx.clock = clock;
  ctx.period_ns = static_cast<std::int64_t>(std::llround(1e9 / camera_component.rate));
  ctx.frames = static_cast<std::uint32_t>(std::llround(duration * camera_component.rate));
  ctx.stall_timeout = stall_timeout;
  return ctx;
}

}  // namespace facetrack::app

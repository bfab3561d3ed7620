// One deployment config (YAML) for every way of running: composed, --only, and launch.
//
// Inputs:  the config file and `--set key.path=value` overrides.
// Outputs: Deployment: the robot, the DDS domain and profile, the clock, the shared facts
//          (camera, geometry), and each component's one config struct, every value validated.
//          Errors are config::ConfigError, one line naming the file, the key and the rule.
// Each component declares its own keys beside its config struct; this file declares only the
// deployment's own and the shared facts, and derives what the components share in one step
// (derive_shared_facts). config/sim.yaml documents every key.
#pragma once

#include <arpa/inet.h>

#include <filesystem>
#include <functional>
#include <memory>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "facetrack/app/bridge.h"
#include "facetrack/app/supervisor.h"
#include "facetrack/base_tilt_driver/driver.h"
#include "facetrack/camera_face_detector/camera_config.h"
#include "facetrack/quantizer_robust_law/quantizer.h"
#include "facetrack/runtime/component.h"
#include "facetrack/runtime/config_schema.h"
#include "facetrack/runtime/dds.h"
#include "facetrack/runtime/security.h"
#include "facetrack/runtime/topics.h"
#include "facetrack/tracking_controller/controller.h"

namespace facetrack::app {

// The robot's body: facts that several components use, declared once (`geometry:`).
struct Geometry {
  model::RobotGeometry robot;  // tilt axis height, camera offset δy
  double wheel_base = 0.40;    // m, D (Table I)
};

// Its keys: `geometry:`.
inline void declare(config::Fields& f, Geometry& g) {
  f.field("wheel_base", g.wheel_base, "m", config::positive(), "D (Table I)");
  f.field("tilt_axis_height", g.robot.tilt_axis_height, "m", config::non_negative(), "above the floor");
  f.field("camera_offset", g.robot.camera_offset, "m", config::in_range(-1.0, 1.0),
          "δy: tilt axis to optical centre along the camera's up axis (not in Table I; measure it)");
}

struct Deployment {
  std::string file;
  std::vector<std::string> overrides;
  std::string robot;
  int domain = 0;
  std::string profile_file;  // absolute
  std::string profile_name = "facetrack";
  // s a process listens to discovery before it starts, to refuse a robot name another deployment
  // on the domain publishes already.
  double discovery_wait = 0.5;
  double command_deadline = 0.5;  // s, real time: see runtime::DdsSettings
  double liveliness_lease = 1.0;  // s
  bool shared_memory = true;      // false: UDP only, so a packet capture sees every sample
  std::string interfaces;         // space-separated IPv4 addresses for the UDP transports; "": the profile's
  // DDS Security: off, on (a key others can read is a warning) or strict (it is refused), and the
  // keystore folder (absolute; facetrack keystore makes it).
  runtime::security::Mode secure = runtime::security::Mode::Off;
  std::string keystore;
  runtime::ClockMode clock = runtime::ClockMode::Realtime;
  double duration = 30.0;  // s of run time
  std::string run_root = "runs";
  double stall_timeout = 10.0;  // s
  // s since the Unix epoch at which the run began; 0: when each process starts. launch sets it
  // for its processes, so all of them, restarted ones too, end at start_time + duration.
  double start_time = 0.0;
  // MB a real-time run folder may hold: each CSV rotates (one older generation kept, .1) at its
  // share of it. 0: no cap. Lockstep runs are bounded by duration and never rotate.
  double record_cap = 1000.0;
  LaunchConfig launch;  // `launch:`, the supervisor of `facetrack launch`
  BridgeConfig bridge;  // `bridge:`, the Foxglove WebSocket server and the live page

  camera_face_detector::CameraModel camera;  // `camera:`, shared by the detector and the controller
  Geometry geometry;

  camera_face_detector::CameraConfig camera_component;
  tracking_controller::TrackingControllerConfig controller;
  quantizer_robust_law::QuantizerConfig quantizer;
  base_tilt_driver::DriverConfig driver;

  runtime::RunContext context(const std::string& run_dir) const;
};

// Its keys: the deployment's own, the shared facts, and a section per component, each declared
// beside that component's config struct.
inline void declare(config::Fields& f, Deployment& d) {
  if (f.reading() && !f.present("robot")) f.fail("robot", "required key is missing");
  f.field("robot", d.robot, "", {}, "names every topic: facetrack/<robot>/...");
  if (f.reading() && !runtime::valid_robot_name(d.robot))
    f.fail("robot", "must be 1 to 32 letters, digits or '_', got '" + d.robot + "'");
  if (f.reading() && !f.present("domain")) f.fail("domain", "required key is missing");
  // Fast DDS maps a domain to UDP ports 7400 + 250 * domain: above 232 they pass 65535.
  f.field("domain", d.domain, "", config::in_range(0, 232), "the DDS domain id");
  f.section("dds", "the Fast DDS XML profile every participant uses", true, [&d](config::Fields& g) {
    if (g.reading() && !g.present("profile")) g.fail("profile", "required key is missing");
    g.field("profile", d.profile_file, "", {}, "relative to this file; the default profile is loopback only");
    if (g.reading()) {
      std::filesystem::path p = d.profile_file;
      if (p.is_relative()) p = std::filesystem::path(g.file_of("profile")).parent_path() / p;
      if (!std::filesystem::is_regular_file(p)) g.fail("profile", "file not found: " + p.string());
      d.profile_file = std::filesystem::absolute(p).lexically_normal().string();
      if (const std::string bad = runtime::profile_file_error(d.profile_file); !bad.empty()) g.fail("profile", bad);
    }
    g.field("participant_profile", d.profile_name, "", {}, "the participant profile in that file");
    g.field("discovery_wait", d.discovery_wait, "s", config::in_range(0.0, 30.0),
            "listened to discovery before starting: a robot another deployment on the domain publishes is refused");
    g.field("command_deadline", d.command_deadline, "s", config::in_range(0.01, 60.0),
            "real time: the longest gap between two commands before both ends report a missed deadline");
    g.field("liveliness_lease", d.liveliness_lease, "s", config::in_range(0.1, 60.0),
            "real time: a command writer not heard from for this long is reported lost");
    g.field("shared_memory", d.shared_memory, "", {},
            "false: the profile's shared-memory transport is left out (UDP only: a capture sees every sample)");
    g.field("interfaces", d.interfaces, "", {},
            "space-separated IPv4 addresses the UDP transports use (\"\": as the profile says)");
    if (g.reading()) {
      std::istringstream words(d.interfaces);
      for (std::string a; words >> a;) {
        in_addr addr{};
        if (inet_pton(AF_INET, a.c_str(), &addr) != 1) g.fail("interfaces", "'" + a + "' is not an IPv4 address");
      }
    }
    using runtime::security::Mode;
    g.option("secure", d.secure, {{"off", Mode::Off}, {"on", Mode::On}, {"strict", Mode::Strict}},
             "DDS Security for every participant: on (a private key others can read is a warning) | strict (it "
             "is refused) | off");
    g.field("keystore", d.keystore, "", {}, "relative to this file: what facetrack keystore made (with secure on)");
    if (g.reading() && d.secure != Mode::Off) {
      if (d.keystore.empty()) g.fail("keystore", "required when secure is on or strict");
      std::filesystem::path p = d.keystore;
      if (p.is_relative()) p = std::filesystem::path(g.file_of("keystore")).parent_path() / p;
      if (!std::filesystem::is_directory(p))
        g.fail("keystore", "no such keystore: " + p.string() + " (facetrack keystore init makes one)");
      d.keystore = std::filesystem::absolute(p).lexically_normal().string();
    }
  });
  f.option("clock", d.clock, {{"lockstep", runtime::ClockMode::Lockstep}, {"realtime", runtime::ClockMode::Realtime}},
           "lockstep: deterministic, faster than real time | realtime: for hardware");
  f.field("duration", d.duration, "s", config::positive(), "of run time");
  f.field("run_root", d.run_root, "", {}, "run folders go under here (relative to the working directory)");
  f.field("stall_timeout", d.stall_timeout, "s", config::positive(),
          "of wall time a lockstep component waits for input before failing");
  f.field("start_time", d.start_time, "s", config::non_negative(),
          "since the Unix epoch: the run ends at start_time + duration in every process (0: when each "
          "process starts; launch sets it)");
  f.field("record_cap", d.record_cap, "MB", config::non_negative(),
          "a real-time run folder's size: each CSV rotates at its share, keeping one older file .1 (0: no cap)");
  f.section("launch", d.launch, "the supervisor of facetrack launch");
  f.section("bridge", d.bridge, "facetrack bridge: Foxglove's WebSocket protocol and the live page");
  f.section("camera", d.camera, "the one camera, shared by the detector and the controller");
  f.section("geometry", d.geometry, "the robot's body");
  f.section("components", "one section per component", true, [&d](config::Fields& c) {
    c.section("camera_face_detector", d.camera_component, "", true);
    c.section("tracking_controller", d.controller, "", true);
    c.section("quantizer_robust_law", d.quantizer, "", true);
    c.section("base_tilt_driver", d.driver, "", true);
  });
}

// Where derive_shared_facts reports a clash: `section` is a dotted key path of a map
// ("components.quantizer_robust_law"), `key` a key in it.
struct ConfigSite {
  std::function<bool(const std::string& section, const char* key)> present;
  std::function<void(const std::string& section, const char* key, const std::string& rule)> fail;
};

// Copies each shared fact to every component that needs it, and takes the lower of the device's
// and the controller side's limits: the wheel base, the camera model and geometry, X_f for the
// overlay, the tilt range for the driver, the device steps for the quantizer, the per-wheel limit
// for the controller, and the driver's clamp. Refuses contradictions through `site`.
void derive_shared_facts(Deployment& d, const ConfigSite& site);

Deployment load_deployment(const std::string& file, const std::vector<std::string>& overrides);

// The resolved deployment as YAML, every key with its unit and rule: reading it back gives the
// same deployment.
void print_deployment(std::ostream& out, const Deployment& d);

// The component registry: every component's name and how to build it from a deployment, in the
// order a process starts them (the driver first, so its RobotState is there for the camera).
struct ComponentEntry {
  std::string name;
  runtime::ComponentPtr (*make)(const Deployment& d, const runtime::RunContext& ctx);
};
const std::vector<ComponentEntry>& registry();
// The registered names joined with ", ", for messages.
std::string component_list();

}  // namespace facetrack::app

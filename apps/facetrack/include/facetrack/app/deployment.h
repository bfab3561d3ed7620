// One deployment config (YAML) for every way of running: composed, --only, and launch.
//
// Inputs:  the config file and `--set key.path=value` overrides.
// Outputs: Deployment: the robot, the DDS domain and profile, the clock, and each component's one
//          config struct, every value validated. Errors are config::ConfigError, one line naming
//          the file, the key and the rule.
// config/sim.yaml documents every key with its unit.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "facetrack/base_tilt_driver/driver.h"
#include "facetrack/camera_face_detector/node.h"
#include "facetrack/quantizer_robust_law/quantizer.h"
#include "facetrack/runtime/component.h"
#include "facetrack/tracking_controller/controller.h"

namespace facetrack::app {

struct Deployment {
  std::string file;
  std::vector<std::string> overrides;
  std::string robot;
  int domain = 0;
  std::string profile_file;       // absolute
  std::string profile_name = "facetrack";
  runtime::ClockMode clock = runtime::ClockMode::Realtime;
  double duration = 30.0;         // s of run time
  std::string run_root = "runs";
  double stall_timeout = 10.0;    // s

  camera_face_detector::CameraConfig camera;
  tracking_controller::TrackingControllerConfig controller;
  bool interpolate_capture_time = true;
  quantizer_robust_law::QuantizerConfig quantizer;
  base_tilt_driver::DriverConfig driver;

  runtime::RunContext context(const std::string& run_dir) const;
};

Deployment load_deployment(const std::string& file, const std::vector<std::string>& overrides);

// The component registry: every component's name and how to build it from a deployment, in the
// order a process starts them (the driver first, so its RobotState is there for the camera).
struct ComponentEntry {
  std::string name;
  std::unique_ptr<runtime::Component> (*make)(const Deployment& d, const runtime::RunContext& ctx);
};
const std::vector<ComponentEntry>& registry();
// The registered names joined with ", ", for messages.
std::string component_list();

}  // namespace facetrack::app

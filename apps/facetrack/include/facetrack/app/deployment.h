// One deployment config (YAML) for every way of running: composed, --only, and launch.
//
// Inputs:  the config file and `--set key.path=value` overrides.
// Outputs: Deployment: the robot, the DDS domain and profile, the clock, and each component's one
//          config struct, every value validated. Errors are config::ConfigError, one line naming
//          the file, the key and the rule.
// config/sim.yaml documents every key with its unit.
#pragma once

#include <string>
#include <vector>

#include "facetrack/base_tilt_driver/driver.h"
#include "facetrack/camera_face_detector/node.h"
#include "facetrack/quantizer_robust_law/quantizer.h"
#include "facetrack/runtime/component.h"
#include "facetrack/tracking_controller/controller.h"

namespace facetrack::app {

// The four components, in pipeline order.
const std::vector<std::string>& component_names();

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
  quantizer_robust_law::QuantizerConfig quantizer;
  base_tilt_driver::DriverConfig driver;

  runtime::RunContext context(const std::string& run_dir) const;
};

Deployment load_deployment(const std::string& file, const std::vector<std::string>& overrides);

}  // namespace facetrack::app

// Running a deployment: components in this process (composed, or --only one), or one process per
// component (launch). Both write the same run folder: one CSV per topic and summary.json.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "facetrack/app/deployment.h"

namespace facetrack::app {

// Creates `explicit_dir` (or a fresh folder under the deployment's run_root) and returns its path.
std::string make_run_dir(const Deployment& d, const std::string& explicit_dir);

// Runs the named components (all four when `only` is empty) until the run completes, a component
// fails, or SIGINT/SIGTERM. Returns the exit code: 0, or 1 when a component failed.
int run_components(const Deployment& d, const std::string& run_dir, const std::optional<std::string>& only);

// Starts `self_exe run CONFIG --only NAME` per component, prefixes each output line with the
// component's name, stops all on SIGINT/SIGTERM, and fails when any child fails.
int launch(const Deployment& d, const std::string& run_dir, const std::string& self_exe);

struct Summary {
  std::uint64_t frames = 0;
  double x_e = 0, y_e = 0, d_e = 0;  // px, final absolute errors
  double min_si = 0;                 // px
  double sim_time = 0;               // s
  double wall_time = 0;              // s
  std::string final_mode;
};

// Reads <run_dir>/tracking_command.csv; writes <run_dir>/summary.json and returns the figures.
Summary write_summary(const Deployment& d, const std::string& run_dir, const std::string& run_mode, double wall_time);

}  // namespace facetrack::app

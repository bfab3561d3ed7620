// facetrack run and facetrack launch: one deployment, composed, --only one component, or one
// process per component.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "facetrack/app/cli.h"
#include "facetrack/app/deployment.h"
#include "facetrack/app/runner.h"
#include "facetrack/base_tilt_driver/serial.h"
#include "facetrack/runtime/config_reader.h"
#include "facetrack/runtime/topics.h"

namespace facetrack::app {

namespace {

const char* kRunUsage =
    "usage: facetrack run CONFIG [--only NAME] [--run-dir DIR] [--set KEY=VALUE]...\n"
    "\n"
    "Runs every component of the deployment CONFIG in this process (composed mode), or only the\n"
    "component NAME (multi-process mode: start the others elsewhere with the same CONFIG).\n"
    "\n"
    "options:\n"
    "  --only NAME         camera_face_detector, tracking_controller, quantizer_robust_law or\n"
    "                      base_tilt_driver\n"
    "  --run-dir DIR       write the run folder here instead of a new folder under run_root\n"
    "  --force             overwrite what an earlier run left in --run-dir\n"
    "  --view              show the camera's frames with the overlay (needs a display)\n"
    "  --record-video FILE write the overlay to FILE (.avi)\n"
    "  --set KEY=VALUE     override a config value, e.g. --set domain=7 or\n"
    "                      --set components.quantizer_robust_law.mode=none (VALUE is YAML)\n"
    "  -h, --help          show this text\n";

const char* kLaunchUsage =
    "usage: facetrack launch CONFIG [--run-dir DIR] [--set KEY=VALUE]...\n"
    "\n"
    "Starts one process per component ('facetrack run CONFIG --only NAME'), prefixes each output\n"
    "line with the component's name, stops them all on SIGINT, SIGTERM or SIGHUP, and exits\n"
    "non-zero if one of them fails.\n"
    "\n"
    "options:\n"
    "  --run-dir DIR       write the run folder here instead of a new folder under run_root\n"
    "  --force             overwrite what an earlier run left in --run-dir\n"
    "  --view              show the camera's frames with the overlay (needs a display)\n"
    "  --record-video FILE write the overlay to FILE (.avi)\n"
    "  --set KEY=VALUE     override a config value (VALUE is YAML)\n"
    "  -h, --help          show this text\n";

struct RunArgs {
  std::string config, run_dir;
  std::optional<std::string> only;
  std::vector<std::string> overrides;
  bool view = false;
  bool force = false;
};

// The files this process writes into the run folder: each of its components' status and the
// topics it publishes (the topic table), and the summary for the top-level process.
std::vector<std::string> files_written(const std::optional<std::string>& only) {
  std::vector<std::string> files;
  for (const auto& e : registry()) {
    if (only && *only != e.name) continue;
    files.push_back("component_status_" + e.name + ".csv");
    for (const auto& t : runtime::topic_table())
      if (t.publisher == e.name) files.push_back(t.suffix + ".csv");
  }
  if (!only) files.push_back("summary.json");
  return files;
}

// Parses the options run and launch share; false on --help.
bool parse(const char* command, const std::vector<std::string>& args, RunArgs& a) {
  const bool run = std::string(command) == "run";
  Options o(command, run ? kRunUsage : kLaunchUsage, args);
  o.positional("CONFIG", a.config)
      .value("--run-dir", a.run_dir)
      .flag("--view", a.view)
      .flag("--force", a.force)
      .repeated("--record-video", a.overrides, "components.camera_face_detector.record_video=")
      .repeated("--set", a.overrides);
  if (run) o.value("--only", a.only);
  if (!o.parse()) return false;
  if (a.view) a.overrides.push_back("components.camera_face_detector.view=true");
  if (a.only) {
    bool known = false;
    for (const auto& e : registry()) known = known || e.name == *a.only;
    if (!known) throw UsageError{"--only: unknown component '" + *a.only + "' (" + component_list() + ")"};
  }
  return true;
}

int run_deployment(const std::string& mode, const RunArgs& a) {
  Deployment d;
  try {
    d = load_deployment(a.config, a.overrides);
  } catch (const config::ConfigError& e) {
    std::cerr << "facetrack: " << e.what() << "\n";
    return 2;
  }
  // A run never overwrites an earlier one's files unless asked to.
  if (!a.run_dir.empty() && !a.force) {
    for (const std::string& f : files_written(a.only)) {
      if (!std::filesystem::exists(std::filesystem::path(a.run_dir) / f)) continue;
      std::cerr << "facetrack: " << a.run_dir << ": holds a run already (" << f << "); give --force to overwrite it\n";
      return 2;
    }
  }
  try {
    const bool top = !a.only.has_value();
    const std::string run_dir = make_run_dir(d, a.run_dir);
    if (top) std::cout << "run folder: " << run_dir << "\n" << std::flush;
    const auto start = std::chrono::steady_clock::now();
    const int code = mode == "launch" ? launch(d, run_dir, self_exe()) : run_components(d, run_dir, a.only);
    if (top) {
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const Summary s = write_summary(d, run_dir, mode, wall);
      std::printf(
          "summary: %s, %llu frames, %.2f s simulated in %.2f s wall; final |x_e| %.4f "
          "|y_e| %.4f |d_e| %.4f px; min SI %.1f px; final mode %s\n",
          mode.c_str(), static_cast<unsigned long long>(s.frames), s.sim_time, s.wall_time, s.x_e, s.y_e, s.d_e,
          s.min_si, s.final_mode.c_str());
      std::printf("summary file: %s/summary.json\n", run_dir.c_str());
    }
    return code;
  } catch (const base_tilt_driver::SerialError& e) {
    // A missing port, a wrong baud rate, a servo that does not answer: nothing was started.
    std::cerr << "facetrack: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "facetrack: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace

int run_main(const std::vector<std::string>& args) {
  RunArgs a;
  return parse("run", args, a) ? run_deployment("composed", a) : 0;
}

int launch_main(const std::vector<std::string>& args) {
  RunArgs a;
  return parse("launch", args, a) ? run_deployment("launch", a) : 0;
}

}  // namespace facetrack::app

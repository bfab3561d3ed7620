// facetrack run and facetrack launch: one deployment, composed, --only one component, or one
// process per component.
#include <signal.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "facetrack/app/cli.h"
#include "facetrack/app/deployment.h"
#include "facetrack/app/runner.h"
#include "facetrack/base_tilt_driver/serial.h"
#include "facetrack/runtime/config_reader.h"
#include "facetrack/runtime/recorder.h"
#include "facetrack/runtime/security.h"
#include "facetrack/runtime/topics.h"

namespace facetrack::app {

namespace {

const char* kRunUsage =
    "usage: facetrack run CONFIG [--only NAME[,NAME...]] [--run-dir DIR] [--set KEY=VALUE]...\n"
    "\n"
    "Runs every component of the deployment CONFIG in this process (composed mode), or only the\n"
    "components named (multi-process mode: start the others elsewhere with the same CONFIG). The\n"
    "last process of a deployment to stop writes the run folder's summary.json.\n"
    "\n"
    "options:\n"
    "  --only NAME[,NAME]  of camera_face_detector, tracking_controller, quantizer_robust_law and\n"
    "                      base_tilt_driver\n"
    "  --run-dir DIR       write the run folder here instead of a new folder under run_root\n"
    "  --force             overwrite what an earlier run left in --run-dir\n"
    "  --append            go on recording into --run-dir after an earlier process of this run\n"
    "                      (what launch gives a restarted process)\n"
    "  --view              show the camera's frames with the overlay (needs a display)\n"
    "  --record-video FILE write the overlay to FILE (.avi)\n"
    "  --set KEY=VALUE     override a config value, e.g. --set domain=7 or\n"
    "                      --set components.quantizer_robust_law.mode=none (VALUE is YAML)\n"
    "  -h, --help          show this text\n";

const char* kLaunchUsage =
    "usage: facetrack launch CONFIG [--only NAME[,NAME...]] [--run-dir DIR] [--set KEY=VALUE]...\n"
    "\n"
    "Starts one process per component, or per group of `launch.groups` ('facetrack run CONFIG\n"
    "--only NAME'), prefixes each output line with the process's name, and supervises them: in\n"
    "real time a crashed process is restarted with backoff (launch.max_restarts within\n"
    "launch.restart_window), a status line per process comes every launch.status_period, and on\n"
    "SIGINT, SIGTERM or SIGHUP every process is stopped (SIGKILL after launch.stop_timeout). Exits\n"
    "non-zero when a process fails for good. When the profile names a discovery server at an\n"
    "address of this host, launch runs it too (docs/deployment.md).\n"
    "\n"
    "options:\n"
    "  --only NAME[,NAME]  this host's components only (the others run elsewhere)\n"
    "  --run-dir DIR       write the run folder here instead of a new folder under run_root\n"
    "  --force             overwrite what an earlier run left in --run-dir\n"
    "  --view              show the camera's frames with the overlay (needs a display)\n"
    "  --record-video FILE write the overlay to FILE (.avi)\n"
    "  --set KEY=VALUE     override a config value (VALUE is YAML)\n"
    "  -h, --help          show this text\n";

struct RunArgs {
  std::string config, run_dir;
  std::optional<std::string> only;
  std::vector<std::string> names;  // --only's, empty for all
  std::vector<std::string> overrides;
  bool view = false;
  bool force = false;
  bool append = false;
};

// The files this process writes into the run folder: each of its components' status and the
// topics it publishes (the topic table), and the summary for the top-level process.
std::vector<std::string> files_written(const std::vector<std::string>& only) {
  std::vector<std::string> files;
  for (const auto& e : registry()) {
    if (!only.empty() && std::find(only.begin(), only.end(), e.name) == only.end()) continue;
    files.push_back("component_status_" + e.name + ".csv");
    for (const auto& t : runtime::topic_table())
      if (t.publisher == e.name) files.push_back(t.suffix + ".csv");
  }
  files.push_back("summary.json");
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
  o.value("--only", a.only);
  if (run) o.flag("--append", a.append);
  if (!o.parse()) return false;
  if (a.view) a.overrides.push_back("components.camera_face_detector.view=true");
  if (a.only) {
    for (const std::string& name : split_list("--only", *a.only)) {
      const auto& known = component_names();
      if (std::find(known.begin(), known.end(), name) == known.end())
        throw UsageError{"--only: unknown component '" + name + "' (" + component_list() + ")"};
      a.names.push_back(name);
    }
  }
  if (a.append && (a.run_dir.empty() || a.force)) throw UsageError{"--append: needs --run-dir, and not --force"};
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
  // Every identity this process takes is checked before anything is announced: Fast DDS itself
  // would only fail to make the participant, without saying which file is wrong.
  try {
    for (const auto& name : a.names.empty() ? component_names() : a.names)
      for (const auto& warning : runtime::security::check(d.keystore, name, d.secure, {d.domain, d.robot}))
        std::cerr << "facetrack: warning: " << warning << "\n";
  } catch (const runtime::security::SecurityError& e) {
    std::cerr << "facetrack: " << e.what() << "\n";
    return 2;
  }
  // A run never overwrites an earlier one's files unless asked to; a rotated file (record_cap) is
  // a run's too. --force removes the rotated ones, which the new run would not replace: its
  // summary would count the old run's rows.
  if (!a.run_dir.empty() && !a.append) {
    // An earlier run's lists of incomplete files, and the room a killed process kept (LastWords),
    // go with --force; they are no run. A live process's room is its own (launch starts its
    // children with --force, one after the other).
    std::error_code listing;
    if (a.force)
      for (const auto& entry : std::filesystem::directory_iterator(a.run_dir, listing)) {
        const std::string name = entry.path().filename().string();
        const bool reserve = name.rfind(".reserve-", 0) == 0;
        if (reserve) {
          const int pid = std::atoi(name.c_str() + 9);
          if (pid > 0 && (::kill(pid, 0) == 0 || errno == EPERM)) continue;
        }
        if (reserve || name.rfind(".incomplete-", 0) == 0) std::filesystem::remove(entry.path(), listing);
      }
    for (const std::string& written : files_written(a.names)) {
      for (const std::string& f : {written, written + ".1"}) {
        const std::filesystem::path path = std::filesystem::path(a.run_dir) / f;
        std::error_code ec;
        const bool there = std::filesystem::exists(path, ec);
        if (ec) {
          std::cerr << "facetrack: --run-dir " << a.run_dir << ": cannot look into it: " << ec.message() << "\n";
          return 2;
        }
        if (!there) continue;
        if (!a.force) {
          std::cerr << "facetrack: " << a.run_dir << ": holds a run already (" << f
                    << "); give --force to overwrite it\n";
          return 2;
        }
        if (f != written && !std::filesystem::remove(path, ec) && ec) {
          std::cerr << "facetrack: " << path.string() << ": cannot remove it (--force): " << ec.message() << "\n";
          return 2;
        }
      }
    }
  }
  try {
    const bool top = a.names.empty();
    const std::string run_dir = make_run_dir(d, a.run_dir);
    if (top || mode == "launch") std::cout << "run folder: " << run_dir << "\n" << std::flush;
    const auto start = std::chrono::steady_clock::now();
    const std::int64_t start_ns = runtime::system_now_ns();
    int code = 0;
    bool last = top;
    LastWords last_words(run_dir);
    if (mode == "launch") {
      // A launch of some components (one host's) leaves the summary to its last child.
      code = launch(d, run_dir, self_exe(), a.names);
    } else {
      Presence presence(run_dir, a.names.empty() ? component_names() : a.names);
      code = run_components(d, run_dir, a.names, a.append);
      // Before the presence lock goes: the last process reads this one's list of incomplete files.
      last_words.release();
      last = presence.last_standing();
      // Each failure was logged by its component when it happened; one in the last flush, after
      // the components had ended, is said here. The summary names them all.
      for (const auto& f : runtime::WriteFailures::all())
        if (!f.reported)
          std::cerr << "facetrack: " << f.path << ": recording ended: " << f.why
                    << " (the file ends at its last whole row)\n";
      if (runtime::WriteFailures::count() > 0) {
        if (!last)
          std::cerr << "facetrack: data lost: " << runtime::WriteFailures::count()
                    << " files of this process are incomplete (the run's summary.json names them)\n";
        if (code == 0) code = kExitDataLost;
      }
    }
    if (last) {
      // A distributed run's summary comes from its last process, from the files present.
      double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (!top)
        wall = static_cast<double>(runtime::system_now_ns() -
                                   (d.start_time > 0.0 ? static_cast<std::int64_t>(d.start_time * 1e9) : start_ns)) *
               1e-9;
      const std::string run_mode = top ? mode : "distributed";
      Summary s;
      try {
        s = write_summary(d, run_dir, run_mode, wall, &last_words);
      } catch (const std::runtime_error& e) {
        std::cerr << "facetrack: " << e.what() << "\n";
        return code == 0 || code == kExitDataLost ? kExitDataLost : code;
      }
      if (!s.incomplete.empty() && code == 0) code = kExitDataLost;
      std::printf(
          "summary: %s, %llu frames, %.2f s simulated in %.2f s wall; final |x_e| %.4f "
          "|y_e| %.4f |d_e| %.4f px; min SI %.1f px; final mode %s\n",
          run_mode.c_str(), static_cast<unsigned long long>(s.frames), s.sim_time, s.wall_time, s.x_e, s.y_e, s.d_e,
          s.min_si, s.final_mode.c_str());
      std::printf("summary file: %s/summary.json\n", run_dir.c_str());
      if (!s.incomplete.empty()) {
        std::fflush(stdout);
        std::cerr << "facetrack: data lost: " << s.incomplete.size()
                  << " files of the run are incomplete (summary.json's incomplete_files names them)\n";
      }
    }
    return code;
  } catch (const RobotInUse& e) {
    // Nothing of this deployment was announced: the one running goes on untouched.
    std::cerr << "facetrack: " << e.what() << "\n";
    return 2;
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

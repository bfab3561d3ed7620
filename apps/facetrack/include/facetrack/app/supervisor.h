// The supervisor of `facetrack launch`: one child process per group of components, restarted
// with backoff when it crashes, stopped within a deadline, and reported on every few seconds.
//
// Inputs:  LaunchConfig (`launch:` in the deployment), the children's exits and output.
// Outputs: restarts, a one-line status per group every status_period, the shared-memory files
//          of a dead child removed, and zero speeds written to the devices of a driver that died
//          (before its successor starts). A child whose component loop stops turning (its
//          heartbeat, runtime/heartbeat.h) for liveness_timeout (the driver: command_timeout + 0.4 s) is
//          hung: reported, killed with SIGKILL, and then handled as a crash.
// A real robot must not lose its controller for good to one crash, nor keep a half-dead
// deployment: a crash is restarted while the restart budget lasts (max_restarts in
// restart_window); past it, every component is stopped and launch exits 1. Lockstep runs are
// deterministic experiments, so a crash there is never papered over by a restart.
#pragma once

#include <sys/types.h>

#include <deque>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "facetrack/runtime/config_schema.h"

namespace facetrack::app {

struct LaunchConfig {
  bool restart = true;             // restart a crashed child (real time only)
  double restart_delay = 0.1;      // s before the first restart; doubled for each further crash
  double restart_delay_max = 1.0;  // s, the longest backoff
  int max_restarts = 5;            // restarts allowed within restart_window
  double restart_window = 60.0;    // s
  double stop_timeout = 3.0;       // s from SIGTERM to SIGKILL when stopping
  double status_period = 5.0;      // s between status lines (0: none)
  // s a component's loop may go without turning (its heartbeat) before its process is taken as
  // hung: reported, killed and restarted like a crashed one. The driver's is its command_timeout
  // and 0.4 s.
  double liveness_timeout = 2.0;
  // Space-separated groups of comma-separated component names, one process per group; empty:
  // one process per component.
  std::string groups;
};

// The registered components' names, in start order (deployment.cpp).
const std::vector<std::string>& component_names();
// The groups of `spec` (LaunchConfig::groups) over `names`, every name in exactly one group, in
// the order of `names` when `spec` is empty. Throws std::invalid_argument with the rule broken.
std::vector<std::vector<std::string>> parse_groups(const std::string& spec, const std::vector<std::string>& names);

inline void declare(config::Fields& f, LaunchConfig& c) {
  f.field("restart", c.restart, "", {}, "restart a crashed process (real time only; lockstep fails instead)");
  f.field("restart_delay", c.restart_delay, "s", config::in_range(0.0, 10.0),
          "before the first restart, doubled for each crash in the window");
  f.field("restart_delay_max", c.restart_delay_max, "s", config::in_range(0.0, 60.0), "the longest backoff");
  f.field("max_restarts", c.max_restarts, "", config::in_range(0, 1000),
          "within restart_window; one more crash stops the deployment");
  f.field("restart_window", c.restart_window, "s", config::positive(), "");
  f.field("stop_timeout", c.stop_timeout, "s", config::in_range(0.1, 60.0),
          "from SIGTERM to SIGKILL when stopping a process");
  f.field("status_period", c.status_period, "s", config::non_negative(), "between status lines (0: none)");
  f.field("liveness_timeout", c.liveness_timeout, "s", config::in_range(0.1, 600.0),
          "a process whose component loop has not turned for this long is hung: reported, killed and restarted "
          "(the driver's deadline is its command_timeout + 0.4 s)");
  f.field("groups", c.groups, "", {},
          "processes: space-separated groups of comma-separated components, e.g. "
          "\"camera_face_detector,tracking_controller quantizer_robust_law,base_tilt_driver\" (\"\": one each)");
  if (!f.reading()) return;
  try {
    parse_groups(c.groups, component_names());
  } catch (const std::invalid_argument& e) {
    f.fail("groups", e.what());
  }
}

// When to restart: a backoff doubling from restart_delay up to restart_delay_max, and no more
// than max_restarts crashes within restart_window.
class RestartPolicy {
 public:
  explicit RestartPolicy(const LaunchConfig& c) : config_(c) {}
  // A crash at `now_s`: the delay before the restart, or nothing when the budget is spent.
  std::optional<double> on_crash(double now_s);
  int restarts() const { return restarts_; }

 private:
  LaunchConfig config_;
  std::deque<double> crashes_;  // within the window
  int restarts_ = 0;
};

// Fast DDS's shared-memory files (/dev/shm/fastrtps_*) that a process has open: its segments and
// ports, named by their lock files. Read from /proc while the process lives.
std::set<std::string> shm_locks_of(pid_t pid, const std::string& shm_dir = "/dev/shm");
// Removes the files of every lock in `locks` that no live process holds any more (the lock file,
// its segment or port, and a port's mutex); returns how many files went. Never touches a lock
// still held: another process may share a port.
std::size_t remove_dead_shm(const std::set<std::string>& locks, const std::string& shm_dir = "/dev/shm");

}  // namespace facetrack::app

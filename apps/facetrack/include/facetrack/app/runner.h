// Running a deployment: components in this process (composed, or --only one), or one process per
// component (launch). Both write the same run folder: one CSV per topic and summary.json.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "facetrack/app/deployment.h"

namespace facetrack::app {

// Creates `explicit_dir` (or a fresh folder under the deployment's run_root) and returns its path.
std::string make_run_dir(const Deployment& d, const std::string& explicit_dir);

// Another participant on the domain publishes a topic of this robot (one robot, one writer).
class RobotInUse : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// This host's claim on a robot's components: a lock per (domain, robot, component) under
// $TMPDIR/facetrack-<uid>/, held while the process lives (the kernel drops it however the process
// ends, so a restart is never refused by its dead predecessor). Throws RobotInUse, naming the
// holder's pid, when another process of this host has one of them.
class HostClaims {
 public:
  HostClaims(const Deployment& d, const std::vector<std::string>& only);
  ~HostClaims();
  HostClaims(const HostClaims&) = delete;
  HostClaims& operator=(const HostClaims&) = delete;

 private:
  std::vector<int> fds_;
};

// Waits up to the deployment's discovery_wait and throws RobotInUse when a live participant
// outside this process already publishes a topic that `only` (all, when empty) would publish.
void check_robot_free(const Deployment& d, const runtime::RunContext& ctx, const std::vector<std::string>& only);

// Runs the named components (all four when `only` is empty) until the run completes (real time:
// at start_time + duration), a component fails, or SIGINT, SIGTERM or SIGHUP. `append`: go on
// recording after an earlier process (a restart). Returns the exit code: 0, or 1 when a
// component failed.
int run_components(const Deployment& d, const std::string& run_dir, const std::vector<std::string>& only,
                   bool append = false);

// The supervisor (supervisor.h): starts `self_exe run CONFIG --only GROUP` per group, restarts
// crashed ones in real time, and stops them all on SIGINT, SIGTERM or SIGHUP. 1 when a process
// failed for good.
// `only`: this host's components (launch --only); empty: all of them.
int launch(const Deployment& d, const std::string& run_dir, const std::string& self_exe,
           const std::vector<std::string>& only = {});

// Who of a deployment's processes is still running in a run folder: each process holds a lock
// on <run_dir>/.<component>.lock for its components while it lives (the kernel drops it however
// the process ends). The last one to stop writes the summary.
class Presence {
 public:
  Presence(const std::string& run_dir, const std::vector<std::string>& components);
  ~Presence();
  Presence(const Presence&) = delete;
  Presence& operator=(const Presence&) = delete;
  // Drops this process's locks; true when no other process holds one.
  bool last_standing();

 private:
  std::string run_dir_;
  std::vector<int> fds_;
};

// Room kept in the run folder for a process's last words: on a full disk its summary.json, and
// the list of its incomplete files, still fit. Two files of blocks set aside when the run starts
// (`.reserve-<pid>-<n>`); a last word is written into one, cut to its length and renamed into
// place, so it needs no block the disk no longer has, and is whole or absent. Other writers
// cannot take the room meanwhile, as they could take freed space.
class LastWords {
 public:
  static constexpr std::size_t kBytes = 16 * 1024;  // each; a summary is about 1 KiB
  explicit LastWords(const std::string& run_dir);
  ~LastWords();  // removes what is left of the reserves
  LastWords(const LastWords&) = delete;
  LastWords& operator=(const LastWords&) = delete;
  // <run_dir>/<name> holding `text`, through a reserve (or a new file when none is left).
  // Throws std::runtime_error naming the file when it cannot be written.
  void write(const std::string& name, const std::string& text);
  // When a write of this process failed (runtime::WriteFailures): <run_dir>/.incomplete-<pid>
  // naming each such file, for the process that writes the summary. The lists stay (a launch's
  // top process writes the summary once more); --force removes them.
  void release();

 private:
  std::string run_dir_;
  std::vector<std::string> reserves_;  // not yet used
};

// A file of the run folder whose recording ended on a failed write, and why.
struct IncompleteFile {
  std::string file;  // its name in the run folder
  std::string error;
};
// Every process's (.incomplete-*, LastWords::release) and this process's own.
std::vector<IncompleteFile> incomplete_files(const std::string& run_dir);

struct Summary {
  std::uint64_t frames = 0;
  double x_e = 0, y_e = 0, d_e = 0;  // px, final absolute errors
  double min_si = 0;                 // px
  double sim_time = 0;               // s
  double wall_time = 0;              // s
  std::string final_mode;
  std::vector<IncompleteFile> incomplete;  // named in summary.json (incomplete_files) when any
};

// Reads <run_dir>/tracking_command.csv; writes <run_dir>/summary.json and returns the figures.
// summary.json is whole or absent: written to a temporary file, checked, then renamed. Throws
// std::runtime_error naming the file when it cannot be written.
// `room`: where a process that kept some writes it (a full disk then still takes it).
Summary write_summary(const Deployment& d, const std::string& run_dir, const std::string& run_mode, double wall_time,
                      LastWords* room = nullptr);

}  // namespace facetrack::app

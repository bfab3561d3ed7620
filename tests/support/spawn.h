// A child process with its output on a pipe, for tests that must act while a run is under way.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace facetrack::test {

class Spawned {
 public:
  explicit Spawned(const std::vector<std::string>& args);  // FACETRACK_BIN args...
  // `program` (a path) with `args`, and `env` ("NAME=value") added to this process's environment.
  Spawned(const std::string& program, const std::vector<std::string>& args, const std::vector<std::string>& env = {});
  ~Spawned();
  // Reads output until a line contains `needle`; false at end of output. Blocks on the pipe.
  bool read_until(const std::string& needle);
  // Reads the rest of the output and waits for the exit; the exit code (128+N for signal N).
  int finish();
  pid_t pid() const { return pid_; }
  const std::string& output() const { return output_; }

 private:
  pid_t pid_ = -1;
  int fd_ = -1;
  std::string output_;
  std::size_t scanned_ = 0;
};

// PIDs of processes whose command line contains every one of `parts`.
std::vector<pid_t> find_processes(const std::vector<std::string>& parts);

}  // namespace facetrack::test

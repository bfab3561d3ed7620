// A process's sign of life for the supervisor that started it (`facetrack launch`): a shared page
// with one slot per component of the process, each holding when that component's loop last
// turned (ns on CLOCK_MONOTONIC, which every process of the host shares). The supervisor reads
// it to tell a process that is alive but stuck (SIGSTOP, a deadlock, a blocked device write)
// from one that works; death alone it sees through waitpid.
//
// Inputs:  the supervisor makes a HeartbeatPage per child and passes it in the environment
//          (FACETRACK_HEARTBEAT=<fd>:<component>,<component>...), the fd open across exec.
// Outputs: heartbeat_slot(name) in the child: the atomic its component stores into on every turn
//          of its loop (Component::wait_for_input), or nullptr when no supervisor asked.
// Why a page and not DDS: a store is a few ns on the loop thread, wakes nobody, needs no
// participant in the supervisor, and works the same with DDS Security (no identity to give it).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace facetrack::runtime {

// ns on CLOCK_MONOTONIC (std::chrono::steady_clock on Linux): comparable across processes.
std::int64_t monotonic_now_ns();

class HeartbeatPage {
 public:
  static constexpr const char* kEnv = "FACETRACK_HEARTBEAT";
  static constexpr std::size_t kMaxSlots = 16;

  // A page for `names` (a child's components, in order). Throws std::runtime_error.
  explicit HeartbeatPage(std::vector<std::string> names);
  ~HeartbeatPage();
  HeartbeatPage(const HeartbeatPage&) = delete;
  HeartbeatPage& operator=(const HeartbeatPage&) = delete;

  // The fd (close-on-exec: the child clears that for its own page only) and the environment
  // value that names it.
  int fd() const { return fd_; }
  std::string env_value() const;
  const std::vector<std::string>& names() const { return names_; }
  // The last beat of slot i (monotonic ns); 0 until the component first beats.
  std::int64_t beat(std::size_t i) const;
  // Every slot back to 0: a successor starts with no beat of its own.
  void clear();

 private:
  std::vector<std::string> names_;
  int fd_ = -1;
  std::atomic<std::int64_t>* slots_ = nullptr;
};

// In a child: the slot of `component` in the page its supervisor passed, or nullptr.
std::atomic<std::int64_t>* heartbeat_slot(const std::string& component);

}  // namespace facetrack::runtime

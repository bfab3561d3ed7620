#include "facetrack/app/supervisor.h"

#include <arpa/inet.h>
#include <dirent.h>
#include <fcntl.h>
#include <ifaddrs.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/signalfd.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <regex>
#include <sstream>
#include <stdexcept>

#include "facetrack/app/cli.h"
#include "facetrack/app/runner.h"
#include "facetrack/runtime/component.h"
#include "facetrack/runtime/heartbeat.h"

namespace facetrack::app {

std::optional<double> RestartPolicy::on_crash(double now_s) {
  crashes_.push_back(now_s);
  while (!crashes_.empty() && crashes_.front() < now_s - config_.restart_window) crashes_.pop_front();
  const int in_window = static_cast<int>(crashes_.size());
  if (!config_.restart || in_window > config_.max_restarts) return std::nullopt;
  ++restarts_;
  return std::min(config_.restart_delay * std::pow(2.0, in_window - 1), config_.restart_delay_max);
}

std::vector<std::vector<std::string>> parse_groups(const std::string& spec, const std::vector<std::string>& names) {
  std::vector<std::vector<std::string>> groups;
  if (spec.find_first_not_of(" \t") == std::string::npos) {
    for (const auto& n : names) groups.push_back({n});
    return groups;
  }
  std::set<std::string> seen;
  std::istringstream words(spec);
  for (std::string word; words >> word;) {
    std::vector<std::string> group;
    std::istringstream members(word);
    for (std::string m; std::getline(members, m, ',');) {
      if (std::find(names.begin(), names.end(), m) == names.end())
        throw std::invalid_argument("unknown component '" + m + "' in group '" + word + "'");
      if (!seen.insert(m).second) throw std::invalid_argument("component '" + m + "' is in two groups");
      group.push_back(m);
    }
    if (group.empty()) throw std::invalid_argument("empty group in '" + spec + "'");
    groups.push_back(group);
  }
  for (const auto& n : names)
    if (!seen.count(n)) throw std::invalid_argument("component '" + n + "' is in no group");
  return groups;
}

namespace {

// Fast DDS's lock files: a segment's (fastrtps_<16 hex>_el|_sl) and a port's (fastrtps_port<N>_el|_sl).
const std::regex& lock_name() {
  static const std::regex re("^fastrtps_([0-9a-z]{16}|port[0-9]{1,5})_(el|sl)$");
  return re;
}

bool held(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool locked = ::flock(fd, LOCK_EX | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  ::close(fd);  // releases the lock if we took it
  return locked;
}

}  // namespace

std::set<std::string> shm_locks_of(pid_t pid, const std::string& shm_dir) {
  std::set<std::string> locks;
  const std::string fd_dir = "/proc/" + std::to_string(pid) + "/fd";
  DIR* dir = ::opendir(fd_dir.c_str());
  if (dir == nullptr) return locks;
  const std::string prefix = shm_dir + "/";
  while (const dirent* e = ::readdir(dir)) {
    char target[512];
    const ssize_t n = ::readlink((fd_dir + "/" + e->d_name).c_str(), target, sizeof target - 1);
    if (n <= 0) continue;
    const std::string path(target, static_cast<std::size_t>(n));
    if (path.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string name = path.substr(prefix.size());
    if (std::regex_match(name, lock_name())) locks.insert(name);
  }
  ::closedir(dir);
  return locks;
}

std::size_t remove_dead_shm(const std::set<std::string>& locks, const std::string& shm_dir) {
  std::size_t removed = 0;
  for (const std::string& lock : locks) {
    const std::string base = lock.substr(0, lock.size() - 3);
    // Its owner's lock (_el) and its users' (_sl) both free: nobody alive has it open.
    const std::string el = shm_dir + "/" + base + "_el", sl = shm_dir + "/" + base + "_sl";
    if (!std::filesystem::exists(shm_dir + "/" + lock) || held(el) || held(sl)) continue;
    std::vector<std::string> files{base + "_el", base + "_sl", base};
    if (base.rfind("fastrtps_port", 0) == 0) files.push_back("sem." + base + "_mutex");
    for (const auto& f : files) removed += ::unlink((shm_dir + "/" + f).c_str()) == 0 ? 1 : 0;
  }
  return removed;
}

namespace {

using Clock = std::chrono::steady_clock;

double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

std::string exit_text(int status) {
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    return std::string("killed by ") +
           (sig == SIGKILL   ? "SIGKILL"
            : sig == SIGSEGV ? "SIGSEGV"
                             : "signal") +
           " (" + std::to_string(sig) + ")";
  }
  return "exited with code " + std::to_string(WEXITSTATUS(status));
}

struct Child {
  Child(std::vector<std::string> g, std::string n, const LaunchConfig& c)
      : group(std::move(g)), name(std::move(n)), policy(c) {}
  std::vector<std::string> group;
  std::string name;  // the group's names joined with '+'
  // A service's command line: the discovery server (`fastdds discovery ...`) or the bridge
  // (`facetrack bridge ...`). Empty for components.
  std::vector<std::string> command;
  bool viewer = false;  // the bridge: the robot runs without it, so its end never stops the others
  RestartPolicy policy;
  pid_t pid = -1;
  int out = -1;
  std::string partial;
  bool running = false;
  bool killed = false;     // by the supervisor, at the stop deadline
  bool stop_sent = false;  // the server: SIGTERM sent once the components had ended
  int starts = 0;
  Clock::time_point started;
  std::optional<Clock::time_point> restart_at;
  std::string last_error = "-";
  std::set<std::string> shm;
  std::unique_ptr<runtime::HeartbeatPage> heartbeat;  // components only
  bool hung = false;                                  // killed for a heartbeat that stopped
};

class Supervisor {
 public:
  Supervisor(const Deployment& d, const std::string& run_dir, const std::string& self_exe,
             const std::vector<std::string>& names)
      : d_(d), run_dir_(run_dir), self_(self_exe), t0_(Clock::now()) {
    // One deadline for every process, however often it restarts: `duration` means the same
    // composed and distributed.
    start_time_ = d.start_time > 0.0 ? d.start_time : static_cast<double>(runtime::system_now_ns()) * 1e-9;
    // The discovery server the profile's participants are clients of, when it is this host's to
    // run (its address is one of this host's): started first, restarted when it dies, and
    // stopped once every component has ended.
    if (const auto server = runtime::discovery_server_of(d.profile_file); server && is_local_address(server->address)) {
      children_.emplace_back(std::vector<std::string>{}, "discovery_server", d.launch);
      children_.back().command = {"fastdds", "discovery",     "-i", std::to_string(server->id),
                                  "-l",      server->address, "-p", std::to_string(server->port)};
    }
    for (auto& g : parse_groups(d.launch.groups, names)) {
      std::string name;
      for (const auto& n : g) name += (name.empty() ? "" : "+") + n;
      children_.emplace_back(g, name, d.launch);
    }
    // The bridge, its own process: a crash of it never touches the robot. It is restarted like
    // the discovery server and stopped once the components have ended; but past its restart
    // budget, or refusing its config or port (exit 2), it is left stopped and the robot goes on.
    if (d.bridge.enabled) {
      children_.emplace_back(std::vector<std::string>{}, "bridge", d.launch);
      children_.back().viewer = true;
      auto& cmd = children_.back().command;
      cmd = {self_exe, "bridge", d.file};
      for (const auto& ov : d.overrides) cmd.insert(cmd.end(), {"--set", ov});
    }
  }

  int run() {
    const sigset_t signals = [] {
      sigset_t s;
      sigemptyset(&s);
      for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGCHLD}) sigaddset(&s, sig);
      return s;
    }();
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);
    sfd_ = signalfd(-1, &signals, SFD_CLOEXEC);
    if (sfd_ < 0) throw std::runtime_error(std::string("signalfd: ") + std::strerror(errno));
    for (auto& c : children_) spawn(c);
    auto next_status = Clock::now() + period(d_.launch.status_period);
    auto next_sample = Clock::now();
    while (!finished()) {
      // 20 ms: a hung driver is found within its deadline and this, its zero within
      // command_timeout + 0.5 s.
      poll_once(std::chrono::milliseconds(20));
      reap();
      check_heartbeats();
      const auto now = Clock::now();
      if (components_finished())
        for (auto& c : children_)
          if (!c.command.empty() && c.running && !c.stop_sent) {
            signal_child(c, SIGTERM);
            c.stop_sent = true;
            c.restart_at.reset();
            if (!stopping_) kill_at_ = now + period(d_.launch.stop_timeout);
            stopping_ = true;
          }
      for (auto& c : children_)
        if (c.restart_at && now >= *c.restart_at && !stopping_) {
          c.restart_at.reset();
          spawn(c);
          say(c.name + " restarted (pid " + std::to_string(c.pid) + ", restart " + std::to_string(c.policy.restarts()) +
              ")");
        }
      if (now >= next_sample) {
        // What a child has open now is what it leaves behind if it dies.
        for (auto& c : children_)
          if (c.running) c.shm.merge(shm_locks_of(c.pid));
        next_sample = now + std::chrono::milliseconds(250);
      }
      if (d_.launch.status_period > 0.0 && now >= next_status) {
        for (const auto& c : children_) say("status: " + status_of(c, now));
        next_status = now + period(d_.launch.status_period);
      }
      // A process that has not ended stop_timeout after the deadline (it stops by itself there) is
      // stopped, and killed after another stop_timeout: launch never waits forever on a hung child.
      if (!stopping_ && d_.clock == runtime::ClockMode::Realtime && !before_deadline(-d_.launch.stop_timeout)) {
        say("the run's end has passed; stopping every component");
        stop_all();
      }
      if (stopping_ && now >= kill_at_) {
        for (auto& c : children_) {
          if (!c.running || c.killed) continue;
          say(c.name + " did not stop within " + config::exact_number(d_.launch.stop_timeout) + " s: SIGKILL");
          signal_child(c, SIGKILL);
          c.killed = true;
        }
      }
    }
    close(sfd_);
    return code_ != 0 ? code_ : data_lost_ ? kExitDataLost : 0;
  }

 private:
  static Clock::duration period(double s) {
    return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
  }

  // A component gets the signal; the discovery server's whole process group does.
  static void signal_child(const Child& c, int sig) { ::kill(c.command.empty() ? c.pid : -c.pid, sig); }

  void say(const std::string& line) { std::cout << "launch: " << line << "\n" << std::flush; }

  std::string status_of(const Child& c, Clock::time_point now) const {
    std::string state;
    if (c.running)
      state = "up (pid " + std::to_string(c.pid) + ", " + fixed(seconds(now - c.started)) + " s)";
    else if (c.restart_at)
      state = "down, restarting";
    else
      state = "exited";
    return c.name + " " + state + ", restarts " + std::to_string(c.policy.restarts()) + ", last error: " + c.last_error;
  }

  static std::string fixed(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.1f", v);
    return b;
  }

  // Whether the run's end (start_time + duration) is more than `margin_s` away.
  bool before_deadline(double margin_s = 1.0) const {
    const double now = static_cast<double>(runtime::system_now_ns()) * 1e-9;
    return now < start_time_ + d_.duration - margin_s;
  }

  bool finished() const {
    for (const auto& c : children_)
      if (c.running || c.out >= 0 || (c.restart_at && !stopping_)) return false;
    return true;
  }

  bool components_finished() const {
    for (const auto& c : children_)
      if (c.command.empty() && (c.running || c.out >= 0 || (c.restart_at && !stopping_))) return false;
    return true;
  }

  // A child alive but stuck (SIGSTOP, a deadlock, a write that never returns) keeps its devices
  // as they were, and no waitpid says so: its heartbeat does. Killed here, it is then a crash
  // like any other: the driver's devices zeroed, restarted within the budget.
  void check_heartbeats() {
    if (stopping_) return;
    const std::int64_t now = runtime::monotonic_now_ns();
    for (auto& c : children_) {
      if (!c.running || c.hung || !c.heartbeat) continue;
      for (std::size_t i = 0; i < c.group.size(); ++i) {
        const std::int64_t beat = c.heartbeat->beat(i);
        if (beat == 0 || beat == INT64_MAX) continue;  // not started yet, or done
        // The driver's: its command_timeout, and 0.4 s for a loaded machine (0.2 s took a driver
        // for hung in the soak on 2 cores, while a restarted controller started); its
        // successor's zero then still reaches the base within command_timeout + 0.5 s.
        const double deadline =
            c.group[i] == "base_tilt_driver" ? d_.driver.command_timeout + 0.4 : d_.launch.liveness_timeout;
        const double late = static_cast<double>(now - beat) * 1e-9;
        if (late <= deadline) continue;
        c.hung = true;
        c.last_error = c.group[i] + " hung: its loop has not turned for " + fixed(late) + " s (deadline " +
                       config::exact_number(deadline) + " s); killed";
        say(c.name + ": " + c.last_error + " (pid " + std::to_string(c.pid) + ")");
        signal_child(c, SIGKILL);
        break;
      }
    }
  }

  static bool is_local_address(const std::string& address) {
    in_addr want{};
    if (inet_pton(AF_INET, address.c_str(), &want) != 1) return false;
    ifaddrs* list = nullptr;
    if (getifaddrs(&list) != 0) return false;
    bool found = false;
    for (ifaddrs* i = list; i != nullptr && !found; i = i->ifa_next)
      found = i->ifa_addr != nullptr && i->ifa_addr->sa_family == AF_INET &&
              reinterpret_cast<sockaddr_in*>(i->ifa_addr)->sin_addr.s_addr == want.s_addr;
    freeifaddrs(list);
    return found;
  }

  void spawn(Child& c) {
    drain(c);
    int fds[2];
    if (pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error("pipe failed");
    std::string only;
    for (const auto& n : c.group) only += (only.empty() ? "" : ",") + n;
    // The launcher has checked the folder for all of them; a restarted process appends to it.
    std::vector<std::string> args{self_, "run",       d_.file,  "--only",
                                  only,  "--run-dir", run_dir_, c.starts > 0 ? "--append" : "--force"};
    for (const auto& ov : d_.overrides) {
      args.push_back("--set");
      args.push_back(ov);
    }
    args.push_back("--set");
    args.push_back("start_time=" + config::exact_number(start_time_));
    if (!c.command.empty()) args = c.command;
    const bool is_server = !c.command.empty();
    // A successor starts unwatched, until its loop first turns.
    if (!is_server && !c.heartbeat) c.heartbeat = std::make_unique<runtime::HeartbeatPage>(c.group);
    if (c.heartbeat) c.heartbeat->clear();
    c.hung = false;
    const int heartbeat_fd = c.heartbeat ? c.heartbeat->fd() : -1;
    if (c.heartbeat) ::setenv(runtime::HeartbeatPage::kEnv, c.heartbeat->env_value().c_str(), 1);
    std::vector<char*> argv;  // built before fork: the child only calls async-signal-safe functions
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const pid_t parent = ::getpid();
    const pid_t pid = fork();
    if (pid != 0) ::unsetenv(runtime::HeartbeatPage::kEnv);  // the child has its copy; no other child gets it
    if (pid < 0) throw std::runtime_error("fork failed");
    if (pid == 0) {
      // A child never outlives its launcher, even one killed with SIGKILL (and one that died
      // before the prctl).
      prctl(PR_SET_PDEATHSIG, SIGTERM);
      // The discovery server forks a process of its own that outlives a signal to the first:
      // it gets a process group, and signals go to the whole group (signal_child()).
      if (is_server) setpgid(0, 0);
      if (::getppid() != parent) _exit(1);
      sigset_t none;
      sigemptyset(&none);
      sigprocmask(SIG_SETMASK, &none, nullptr);
      dup2(fds[1], STDOUT_FILENO);
      dup2(fds[1], STDERR_FILENO);
      if (heartbeat_fd >= 0) fcntl(heartbeat_fd, F_SETFD, 0);  // its own page only, across exec
      execvp(argv[0], argv.data());
      _exit(127);
    }
    close(fds[1]);
    c.pid = pid;
    if (is_server) setpgid(pid, pid);  // as the child does: whichever runs first
    c.out = fds[0];
    c.running = true;
    c.killed = false;
    c.started = Clock::now();
    ++c.starts;
  }

  // The rest of a dead child's output, before its successor's.
  void drain(Child& c) {
    while (c.out >= 0) read_output(c);
  }

  void read_output(Child& c) {
    char buf[4096];
    const ssize_t n = read(c.out, buf, sizeof buf);
    if (n < 0 && errno == EINTR) return;
    if (n <= 0) {
      if (!c.partial.empty()) emit(c, c.partial);
      c.partial.clear();
      close(c.out);
      c.out = -1;
      return;
    }
    c.partial.append(buf, static_cast<std::size_t>(n));
    for (auto nl = c.partial.find('\n'); nl != std::string::npos; nl = c.partial.find('\n')) {
      emit(c, c.partial.substr(0, nl));
      c.partial.erase(0, nl + 1);
    }
  }

  void emit(Child& c, const std::string& line) {
    std::cout << c.name << " | " << line << "\n" << std::flush;
    for (const char* level : {"] [error] ", "] [critical] "}) {
      const auto at = line.find(level);
      if (at != std::string::npos) c.last_error = line.substr(at + std::strlen(level));
    }
    if (line.rfind("facetrack: ", 0) == 0) c.last_error = line.substr(11);  // why it would not start
    // An error that has cleared is not the process's last error any more.
    if (line.find("] [info] device fault cleared") != std::string::npos) c.last_error = "-";
  }

  void poll_once(std::chrono::milliseconds timeout) {
    std::vector<pollfd> fds{{sfd_, POLLIN, 0}};
    for (auto& c : children_) fds.push_back({c.out, static_cast<short>(c.out >= 0 ? POLLIN : 0), 0});
    if (poll(fds.data(), fds.size(), static_cast<int>(timeout.count())) < 0) return;
    if (fds[0].revents & POLLIN) {
      signalfd_siginfo info{};
      if (read(sfd_, &info, sizeof info) == sizeof info && info.ssi_signo != SIGCHLD && !stopping_) {
        say("signal " + std::to_string(info.ssi_signo) + ", stopping every component");
        stop_all();
      }
    }
    for (std::size_t i = 0; i < children_.size(); ++i)
      if (children_[i].out >= 0 && (fds[i + 1].revents & (POLLIN | POLLHUP))) read_output(children_[i]);
  }

  void stop_all() {
    if (stopping_) return;
    stopping_ = true;
    kill_at_ = Clock::now() + period(d_.launch.stop_timeout);
    for (auto& c : children_) {
      c.restart_at.reset();
      if (c.running) signal_child(c, SIGTERM);
    }
  }

  void reap() {
    int status = 0;
    for (pid_t pid; (pid = waitpid(-1, &status, WNOHANG)) > 0;) {
      for (auto& c : children_) {
        if (!c.running || c.pid != pid) continue;
        c.running = false;
        on_exit(c, status);
      }
    }
  }

  // A driver that died left its devices as they were: a Create 2 keeps driving its last Drive
  // Direct. Open them here and write zero before anything restarts (best effort: a device that
  // is gone has nothing to stop).
  void zero_devices(const Child& c) {
    if (std::find(c.group.begin(), c.group.end(), "base_tilt_driver") == c.group.end()) return;
    // Each device on its own: a base that is gone must not keep the tilt from being stopped.
    try {
      const auto base = d_.driver.open_base();
      base->configure();
      base->deactivate();
      say(c.name + ": zero speeds written to the base it left");
    } catch (const std::exception& e) {
      say(c.name + ": could not stop the base it left: " + e.what());
    }
    try {
      const auto tilt = d_.driver.open_tilt();
      tilt->configure();
      tilt->deactivate();
    } catch (const std::exception& e) {
      say(c.name + ": could not stop the tilt it left: " + e.what());
    }
  }

  void on_exit(Child& c, int status) {
    if (!c.command.empty()) {
      on_server_exit(c, status);
      return;
    }
    // Exit code 3: the process ran to its end, but a write of its failed (kExitDataLost): it is
    // not restarted, and launch says so in its own exit code.
    const bool lost = WIFEXITED(status) && WEXITSTATUS(status) == kExitDataLost;
    if (lost) {
      data_lost_ = true;
      c.last_error = "data lost (a write failed: summary.json names the incomplete files)";
    }
    const bool clean = WIFEXITED(status) && (WEXITSTATUS(status) == 0 || lost);
    if (!clean && WIFSIGNALED(status)) zero_devices(c);
    if (!clean) {
      // What a killed process could not remove itself: the room it kept for its last words.
      for (const char* n : {"-0", "-1"}) ::unlink((run_dir_ + "/.reserve-" + std::to_string(c.pid) + n).c_str());
      if (!(WIFEXITED(status) && WEXITSTATUS(status) == 2) && !c.hung) c.last_error = exit_text(status);
      if (const std::size_t n = remove_dead_shm(c.shm))
        say(c.name + ": removed " + std::to_string(n) + " shared-memory files it left");
      c.shm.clear();
    }
    if (clean || stopping_) {
      if (!clean && !c.killed) code_ = 1;
      // Real time: every process ends at the same deadline, so one that ends early (a video that
      // ran out, a SIGTERM of its own) leaves a deployment that cannot work: stop the rest.
      if (clean && !stopping_ && d_.clock == runtime::ClockMode::Realtime && before_deadline()) {
        say(c.name + " ended before the run's end; stopping the others");
        stop_all();
      }
      return;
    }
    // Exit code 2 is a refusal to start (config, hardware, a robot name in use): a restart would
    // only be refused again.
    const bool refused = WIFEXITED(status) && WEXITSTATUS(status) == 2;
    if (d_.clock == runtime::ClockMode::Lockstep || !d_.launch.restart || refused) {
      say(c.name + " " + exit_text(status) + (refused ? " (refused to start: " + c.last_error + ")" : "") +
          "; stopping the others");
      code_ = 1;
      stop_all();
      return;
    }
    restart_or_stop(c);
  }

  // A crash: a restart after the policy's backoff, or, past its budget, the end of the deployment.
  void restart_or_stop(Child& c) {
    const double now = seconds(Clock::now() - t0_);
    if (const auto delay = c.policy.on_crash(now)) {
      say(c.name + " " + c.last_error + "; restart " + std::to_string(c.policy.restarts()) + " in " +
          config::exact_number(*delay) + " s");
      c.restart_at = Clock::now() + period(*delay);
      return;
    }
    if (c.viewer) {
      say(c.name + " " + c.last_error + ", more than " + std::to_string(d_.launch.max_restarts) + " crashes in " +
          config::exact_number(d_.launch.restart_window) + " s; not restarted, the robot goes on");
      return;
    }
    say(c.name + " " + c.last_error + ", more than " + std::to_string(d_.launch.max_restarts) + " crashes in " +
        config::exact_number(d_.launch.restart_window) + " s; stopping the others");
    code_ = 1;
    stop_all();
  }

  // The discovery server ends only when told to: any other end is a crash, restarted within the
  // same budget as a component's (the clients find it again by themselves).
  void on_server_exit(Child& c, int status) {
    if (c.stop_sent || stopping_) return;
    c.last_error = exit_text(status);
    if (c.viewer && WIFEXITED(status) && WEXITSTATUS(status) == 2) {
      say(c.name + " " + c.last_error + " (its config or port: its line above); not restarted, the robot goes on");
      return;
    }
    restart_or_stop(c);
  }

  const Deployment& d_;
  std::string run_dir_, self_;
  Clock::time_point t0_;
  double start_time_ = 0.0;
  std::vector<Child> children_;
  int sfd_ = -1;
  bool stopping_ = false;
  Clock::time_point kill_at_;
  int code_ = 0;
  bool data_lost_ = false;  // a process ended with kExitDataLost
};

}  // namespace

int launch(const Deployment& d, const std::string& run_dir, const std::string& self_exe,
           const std::vector<std::string>& only) {
  return Supervisor(d, run_dir, self_exe, only.empty() ? component_names() : only).run();
}

}  // namespace facetrack::app

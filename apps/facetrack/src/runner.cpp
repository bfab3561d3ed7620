#include "facetrack/app/runner.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/signalfd.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace facetrack::app {
namespace {

sigset_t stop_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGHUP);  // a closed terminal or ssh session stops the run cleanly
  return set;
}

}  // namespace

std::string make_run_dir(const Deployment& d, const std::string& explicit_dir) {
  std::filesystem::path dir;
  if (!explicit_dir.empty()) {
    dir = explicit_dir;
  } else {
    const std::time_t now = std::time(nullptr);
    std::tm tm{};
    localtime_r(&now, &tm);
    char stamp[32];
    std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &tm);
    dir = std::filesystem::path(d.run_root) / (d.robot + "-" + stamp + "-" + std::to_string(::getpid()));
  }
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir.string() + ": cannot create run folder: " + ec.message());
  return std::filesystem::absolute(dir).lexically_normal().string();
}

int run_components(const Deployment& d, const std::string& run_dir, const std::optional<std::string>& only) {
  // Block the stop signals before any thread exists, so every thread (DDS ones included) inherits
  // the mask and only the watcher below receives them.
  const sigset_t signals = stop_signals();
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  const runtime::RunContext ctx = d.context(run_dir);
  runtime::Wakeup wake;
  std::vector<runtime::ComponentPtr> components;
  for (const auto& entry : registry())
    if (!only || *only == entry.name) components.push_back(entry.make(d, ctx));

  std::atomic<bool> done{false};
  std::atomic<int> signalled{0};
  std::thread watcher([&] {
    const timespec tick{0, 100 * 1000 * 1000};
    while (!done.load()) {
      const int sig = sigtimedwait(&signals, nullptr, &tick);
      if (sig > 0) {
        signalled.store(sig);
        wake.notify();
      }
    }
  });

  for (auto& c : components) c->start(&wake);
  const auto start = std::chrono::steady_clock::now();
  std::uint64_t seen = 0;
  bool stopping = false;
  while (true) {
    bool all = true, failed = false;
    for (auto& c : components) {
      all = all && c->finished();
      failed = failed || c->failed();
    }
    if (all) break;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const bool timeout = !ctx.lockstep() && elapsed >= d.duration;
    if (!stopping && (failed || signalled.load() != 0 || timeout)) {
      stopping = true;
      for (auto& c : components) c->request_stop();
    }
    bool gui = false;
    for (auto& c : components) {
      if (!c->has_gui()) continue;
      c->pump_gui();
      gui = true;
    }
    wake.wait(seen, gui ? std::chrono::milliseconds(runtime::Component::gui_period) : std::chrono::milliseconds(200));
  }
  int code = 0;
  for (auto& c : components) {
    c->join();
    c->close_gui();
    if (c->failed()) {
      std::cerr << "facetrack: " << c->name() << " failed: " << c->last_error() << "\n";
      code = 1;
    }
  }
  components.clear();
  done.store(true);
  watcher.join();
  return code;
}

int launch(const Deployment& d, const std::string& run_dir, const std::string& self_exe) {
  const sigset_t signals = [] {
    sigset_t s = stop_signals();
    sigaddset(&s, SIGCHLD);
    return s;
  }();
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  const int sfd = signalfd(-1, &signals, SFD_CLOEXEC);
  if (sfd < 0) throw std::runtime_error(std::string("signalfd: ") + std::strerror(errno));

  struct Child {
    std::string name;
    pid_t pid = -1;
    int out = -1;
    std::string partial;
    bool exited = false;
    int code = 0;
  };
  std::vector<Child> children;
  for (const auto& entry : registry()) {
    const std::string& name = entry.name;
    int fds[2];
    if (pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error("pipe failed");
    // The launcher has checked the folder for all of them.
    std::vector<std::string> args{self_exe, "run", d.file, "--only", name, "--run-dir", run_dir, "--force"};
    for (const auto& ov : d.overrides) {
      args.push_back("--set");
      args.push_back(ov);
    }
    const pid_t pid = fork();
    if (pid < 0) throw std::runtime_error("fork failed");
    if (pid == 0) {
      // A child never outlives its launcher, even one killed with SIGKILL.
      prctl(PR_SET_PDEATHSIG, SIGTERM);
      sigset_t none;
      sigemptyset(&none);
      sigprocmask(SIG_SETMASK, &none, nullptr);
      dup2(fds[1], STDOUT_FILENO);
      dup2(fds[1], STDERR_FILENO);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(self_exe.c_str(), argv.data());
      _exit(127);
    }
    close(fds[1]);
    children.push_back({name, pid, fds[0], "", false, 0});
  }

  auto emit = [](const Child& c, const std::string& line) {
    std::cout << c.name << " | " << line << "\n" << std::flush;
  };
  auto stop_all = [&] {
    for (auto& c : children)
      if (!c.exited) kill(c.pid, SIGTERM);
  };

  int code = 0;
  bool stopping = false;
  std::size_t open_pipes = children.size();
  while (true) {
    std::vector<pollfd> fds{{sfd, POLLIN, 0}};
    for (auto& c : children) fds.push_back({c.out, static_cast<short>(c.out >= 0 ? POLLIN : 0), 0});
    if (poll(fds.data(), fds.size(), 1000) < 0 && errno != EINTR) break;
    if (fds[0].revents & POLLIN) {
      signalfd_siginfo info{};
      if (read(sfd, &info, sizeof info) == sizeof info && sigismember(&signals, static_cast<int>(info.ssi_signo)) &&
          info.ssi_signo != SIGCHLD && !stopping) {
        std::cout << "launch: signal " << info.ssi_signo << ", stopping every component\n";
        stopping = true;
        stop_all();
      }
    }
    for (std::size_t i = 0; i < children.size(); ++i) {
      Child& c = children[i];
      if (c.out < 0 || !(fds[i + 1].revents & (POLLIN | POLLHUP))) continue;
      char buf[4096];
      const ssize_t n = read(c.out, buf, sizeof buf);
      if (n <= 0) {
        if (!c.partial.empty()) emit(c, c.partial);
        close(c.out);
        c.out = -1;
        --open_pipes;
        continue;
      }
      c.partial.append(buf, static_cast<std::size_t>(n));
      for (auto nl = c.partial.find('\n'); nl != std::string::npos; nl = c.partial.find('\n')) {
        emit(c, c.partial.substr(0, nl));
        c.partial.erase(0, nl + 1);
      }
    }
    for (auto& c : children) {
      if (c.exited) continue;
      int status = 0;
      if (waitpid(c.pid, &status, WNOHANG) != c.pid) continue;
      c.exited = true;
      c.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      if (c.code != 0) {
        std::cout << "launch: " << c.name << " exited with code " << c.code << "; stopping the others\n";
        code = 1;
        if (!stopping) {
          stopping = true;
          stop_all();
        }
      }
    }
    bool all_exited = open_pipes == 0;
    for (auto& c : children) all_exited = all_exited && c.exited;
    if (all_exited) break;
  }
  close(sfd);
  return code;
}

Summary write_summary(const Deployment& d, const std::string& run_dir, const std::string& run_mode, double wall_time) {
  Summary s;
  s.wall_time = wall_time;
  std::ifstream in(run_dir + "/tracking_command.csv");
  std::string line;
  std::map<std::string, std::size_t> col;
  if (std::getline(in, line)) {
    std::stringstream ss(line);
    std::size_t i = 0;
    for (std::string name; std::getline(ss, name, ',');) col[name] = i++;
  }

  s.min_si = INFINITY;
  int mode = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string v; std::getline(ss, v, ',');) f.push_back(v);
    if (f.size() < col.size()) continue;
    ++s.frames;
    s.x_e = std::abs(std::stod(f[col["x_e"]]));
    s.y_e = std::abs(std::stod(f[col["y_e"]]));
    s.d_e = std::abs(std::stod(f[col["d_e"]]));
    mode = std::stoi(f[col["mode"]]);
    const double si = std::stod(f[col["si"]]);
    // SI means something only where a face was measured.
    if (mode == msg::CONTROLLER_TRACKING || mode == msg::CONTROLLER_PID_FALLBACK) s.min_si = std::min(s.min_si, si);
  }
  if (!std::isfinite(s.min_si)) s.min_si = 0.0;
  const double period = 1.0 / d.camera_component.rate;
  // Frames times the period: stamps are capture times, which a camera delay shifts.
  s.sim_time = static_cast<double>(s.frames) * period;
  s.final_mode = s.frames == 0 ? "NONE" : runtime::controller_mode_name(mode);

  std::ofstream out(run_dir + "/summary.json");
  out.precision(12);
  out << "{\n"
      << "  \"robot\": \"" << d.robot << "\",\n"
      << "  \"run_mode\": \"" << run_mode << "\",\n"
      << "  \"clock\": \"" << (d.clock == runtime::ClockMode::Lockstep ? "lockstep" : "realtime") << "\",\n"
      << "  \"frames\": " << s.frames << ",\n"
      << "  \"final_abs_x_e_px\": " << s.x_e << ",\n"
      << "  \"final_abs_y_e_px\": " << s.y_e << ",\n"
      << "  \"final_abs_d_e_px\": " << s.d_e << ",\n"
      << "  \"min_si_px\": " << s.min_si << ",\n"
      << "  \"final_mode\": \"" << s.final_mode << "\",\n"
      << "  \"rho_beta\": [" << d.controller.rho.x() * d.controller.beta.x() << ", "
      << d.controller.rho.y() * d.controller.beta.y() << ", " << d.controller.rho.z() * d.controller.beta.z() << "],\n"
      << "  \"si_threshold_px\": " << d.controller.si_threshold << ",\n"
      << "  \"sim_time_s\": " << s.sim_time << ",\n"
      << "  \"wall_time_s\": " << s.wall_time << "\n"
      << "}\n";
  return s;
}

}  // namespace facetrack::app

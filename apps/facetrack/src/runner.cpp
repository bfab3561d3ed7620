#include "facetrack/app/runner.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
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
#include <system_error>
#include <thread>

#include "facetrack/runtime/csv_table.h"
#include "facetrack/runtime/recorder.h"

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

Presence::Presence(const std::string& run_dir, const std::vector<std::string>& components) : run_dir_(run_dir) {
  for (const auto& name : components) {
    const int fd = ::open((run_dir + "/." + name + ".lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_SH) == 0)
      fds_.push_back(fd);
    else
      ::close(fd);
  }
}

Presence::~Presence() {
  for (int fd : fds_) ::close(fd);
}

bool Presence::last_standing() {
  for (int fd : fds_) ::close(fd);
  fds_.clear();
  for (const auto& name : component_names()) {
    const int fd = ::open((run_dir_ + "/." + name + ".lock").c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) continue;  // never ran here
    const bool free = ::flock(fd, LOCK_EX | LOCK_NB) == 0;
    ::close(fd);
    if (!free) return false;
  }
  return true;
}

HostClaims::HostClaims(const Deployment& d, const std::vector<std::string>& only) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("facetrack-" + std::to_string(::getuid()));
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  for (const auto& name : component_names()) {
    if (!only.empty() && std::find(only.begin(), only.end(), name) == only.end()) continue;
    const std::string path =
        (dir / ("domain" + std::to_string(d.domain) + "-" + d.robot + "-" + name + ".lock")).string();
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) continue;  // no claim possible here: discovery still checks
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      char text[32] = {};
      const ssize_t n = ::pread(fd, text, sizeof text - 1, 0);
      ::close(fd);
      throw RobotInUse("robot '" + d.robot + "' is in use on domain " + std::to_string(d.domain) + ": its " + name +
                       " runs on " + runtime::host_name() + ", pid " +
                       std::string(text, n > 0 ? static_cast<std::size_t>(n) : 0) +
                       "; stop it, or give this deployment another robot name");
    }
    const std::string pid = std::to_string(::getpid());
    if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, pid.data(), pid.size(), 0) < 0) {
      // The claim holds by the lock; the pid is only for the message.
    }
    fds_.push_back(fd);
  }
}

HostClaims::~HostClaims() {
  for (int fd : fds_) ::close(fd);
}

void check_robot_free(const Deployment& d, const runtime::RunContext& ctx, const std::vector<std::string>& only) {
  std::vector<std::string> topics, participants;
  for (const auto& name : component_names())
    if (only.empty() || std::find(only.begin(), only.end(), name) != only.end())
      participants.push_back(runtime::participant_name(d.robot, name));
  for (const auto& t : runtime::topic_table()) {
    if (t.kind == runtime::TopicKind::Status) continue;  // every component publishes status
    if (only.empty() || std::find(only.begin(), only.end(), t.publisher) != only.end())
      topics.push_back(runtime::topic_name(d.robot, t.suffix));
  }
  // A participant that only listens: nothing of this process is announced until the check passes,
  // so a refused second deployment leaves the first one's run untouched.
  // It takes the identity of this process's first component: it makes no endpoint.
  runtime::DdsSettings dds = ctx.dds;
  dds.identity = only.empty() ? component_names().front() : only.front();
  runtime::Participant probe(dds, "startup_check", ctx.lockstep());
  runtime::PeerWriter who;
  const auto deadline =
      std::chrono::steady_clock::now() +
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(d.discovery_wait));
  const std::string found = probe.discovery().wait_for_foreign_writer(topics, participants, deadline, who);
  if (found.empty()) return;
  const bool topic = found.find('/') != std::string::npos;
  throw RobotInUse("robot '" + d.robot + "' is in use on domain " + std::to_string(d.domain) + ": " +
                   (topic ? found + " is published by " + who.describe() : who.describe() + " is running") +
                   "; stop it, or give this deployment another robot name");
}

int run_components(const Deployment& d, const std::string& run_dir, const std::vector<std::string>& only, bool append) {
  // Block the stop signals before any thread exists, so every thread (DDS ones included) inherits
  // the mask and only the watcher below receives them.
  const sigset_t signals = stop_signals();
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  runtime::RunContext ctx = d.context(run_dir);
  ctx.record.append = append;
  if (append) ctx.dds.shared_memory = false;  // a restarted process talks UDP (DdsSettings::shared_memory)
  if (ctx.start_ns == 0) ctx.start_ns = runtime::system_now_ns();
  const std::int64_t deadline_ns = ctx.start_ns + static_cast<std::int64_t>(std::llround(d.duration * 1e9));
  // One robot, one writer: this host's claims first (exact, and free the moment a process dies),
  // then discovery for the other hosts.
  const HostClaims claims(d, only);
  check_robot_free(d, ctx, only);
  runtime::Wakeup wake;
  std::vector<runtime::ComponentPtr> components;
  for (const auto& entry : registry())
    if (only.empty() || std::find(only.begin(), only.end(), entry.name) != only.end())
      components.push_back(entry.make(d, ctx));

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
  std::uint64_t seen = 0;
  bool stopping = false;
  while (true) {
    bool all = true, failed = false;
    for (auto& c : components) {
      all = all && c->finished();
      failed = failed || c->failed();
    }
    if (all) break;
    // Real time: every process of the deployment ends at the same instant.
    const std::int64_t left_ns = deadline_ns - runtime::system_now_ns();
    const bool timeout = !ctx.lockstep() && left_ns <= 0;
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
    auto wait = gui ? std::chrono::milliseconds(runtime::Component::gui_period) : std::chrono::milliseconds(200);
    if (!ctx.lockstep() && !stopping)
      wait = std::min(wait, std::chrono::milliseconds(std::max<std::int64_t>(1, left_ns / 1000000)));
    wake.wait(seen, wait);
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

LastWords::LastWords(const std::string& run_dir) : run_dir_(run_dir) {
  for (int n = 0; n < 2; ++n) {
    const std::string path = run_dir + "/.reserve-" + std::to_string(::getpid()) + "-" + std::to_string(n);
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) continue;  // no room even now: the first row's write will say so
    // Blocks the filesystem really sets aside (zeros written would be stored as nothing by a
    // compressing one); written, where it cannot.
    bool kept = ::posix_fallocate(fd, 0, static_cast<off_t>(kBytes)) == 0;
    if (!kept) {
      const std::string zeros(kBytes, '\0');
      kept = ::write(fd, zeros.data(), zeros.size()) == static_cast<ssize_t>(zeros.size());
    }
    ::close(fd);
    if (kept)
      reserves_.push_back(path);
    else
      ::unlink(path.c_str());
  }
}

LastWords::~LastWords() {
  for (const auto& r : reserves_) ::unlink(r.c_str());
}

namespace {

// `text` into `file` (a reserve, or a new one), cut to its length, then renamed to `target`.
void write_whole(const std::string& file, const std::string& target, const std::string& text) {
  errno = 0;
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
  bool ok = fd >= 0;
  std::size_t done = 0;
  while (ok && done < text.size()) {
    const ssize_t n = ::pwrite(fd, text.data() + done, text.size() - done, static_cast<off_t>(done));
    if (n < 0 && errno == EINTR) continue;
    ok = n > 0;
    if (ok) done += static_cast<std::size_t>(n);
  }
  ok = ok && ::ftruncate(fd, static_cast<off_t>(text.size())) == 0;
  const std::string why = ok ? "" : std::generic_category().message(errno != 0 ? errno : ENOSPC);
  if (fd >= 0) ::close(fd);
  if (ok && ::rename(file.c_str(), target.c_str()) == 0) return;
  const std::string failed = why.empty() ? std::generic_category().message(errno) : why;
  ::unlink(file.c_str());
  throw std::runtime_error(target + ": cannot write: " + failed);
}

}  // namespace

void LastWords::write(const std::string& name, const std::string& text) {
  std::string file = run_dir_ + "/." + name + "." + std::to_string(::getpid());
  if (!reserves_.empty()) {
    file = reserves_.back();
    reserves_.pop_back();
  }
  write_whole(file, run_dir_ + "/" + name, text);
}

void LastWords::release() {
  const auto failures = runtime::WriteFailures::all();
  if (failures.empty()) return;
  std::string text;
  for (const auto& f : failures) text += f.path.substr(f.path.rfind('/') + 1) + "\t" + f.why + "\n";
  try {
    write(".incomplete-" + std::to_string(::getpid()), text);
  } catch (const std::runtime_error& e) {
    std::cerr << "facetrack: " << e.what() << " (the list of this process's incomplete files)\n";
  }
}

std::vector<IncompleteFile> incomplete_files(const std::string& run_dir) {
  std::vector<IncompleteFile> out;
  auto add = [&out](const std::string& file, const std::string& error) {
    for (const auto& f : out)
      if (f.file == file) return;
    out.push_back({file, error});
  };
  for (const auto& f : runtime::WriteFailures::all()) add(f.path.substr(f.path.rfind('/') + 1), f.why);
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(run_dir, ec)) {
    if (entry.path().filename().string().rfind(".incomplete-", 0) != 0) continue;
    std::ifstream in(entry.path());
    for (std::string line; std::getline(in, line);) {
      const auto tab = line.find('\t');
      if (tab != std::string::npos) add(line.substr(0, tab), line.substr(tab + 1));
    }
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.file < b.file; });
  return out;
}

namespace {

std::string json_string(const std::string& v) {
  std::string out = "\"";
  for (const char c : v) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) >= 0x20) out += c;
  }
  return out + "\"";
}

}  // namespace

Summary write_summary(const Deployment& d, const std::string& run_dir, const std::string& run_mode, double wall_time,
                      LastWords* room) {
  Summary s;
  s.incomplete = incomplete_files(run_dir);
  s.wall_time = wall_time;
  s.min_si = INFINITY;
  int mode = 0;
  // The older generation of a rotated file first (record_cap), then the current one. A run
  // folder without the controller's file (another host's share of a distributed run) has no frames.
  const std::string cmd_path = run_dir + "/tracking_command.csv";
  if (std::filesystem::exists(cmd_path)) {
    const auto cmd = runtime::CsvTable::read(
        cmd_path, {runtime::topic_info(runtime::Topic<msg::TrackingCommand>::spec.suffix).columns, false, true});
    const auto &x_e = cmd["x_e"], &y_e = cmd["y_e"], &d_e = cmd["d_e"], &modes = cmd["mode"], &si = cmd["si"];
    s.frames = cmd.rows;
    for (std::size_t i = 0; i < cmd.rows; ++i) {
      mode = static_cast<int>(modes[i]);
      // SI means something only where a face was measured.
      if (mode == msg::CONTROLLER_TRACKING || mode == msg::CONTROLLER_PID_FALLBACK)
        s.min_si = std::min(s.min_si, si[i]);
    }
    if (cmd.rows > 0) {
      s.x_e = std::abs(x_e.back());
      s.y_e = std::abs(y_e.back());
      s.d_e = std::abs(d_e.back());
    }
  }
  if (!std::isfinite(s.min_si)) s.min_si = 0.0;
  const double period = 1.0 / d.camera_component.rate;
  // Frames times the period: stamps are capture times, which a camera delay shifts.
  s.sim_time = static_cast<double>(s.frames) * period;
  s.final_mode = s.frames == 0 ? "NONE" : runtime::controller_mode_name(mode);

  // Written whole, then renamed into place: two processes ending together never interleave, and
  // it is whole or absent.
  std::ostringstream out;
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
      << "  \"wall_time_s\": " << s.wall_time;
  // Only when some are: a run with every file whole has the summary it always had.
  if (!s.incomplete.empty()) {
    out << ",\n  \"incomplete_files\": [";
    for (std::size_t i = 0; i < s.incomplete.size(); ++i)
      out << (i ? ", " : "") << "{\"file\": " << json_string(s.incomplete[i].file)
          << ", \"error\": " << json_string(s.incomplete[i].error) << "}";
    out << "]";
  }
  out << "\n}\n";
  if (room != nullptr)
    room->write("summary.json", out.str());
  else
    write_whole(run_dir + "/.summary.json." + std::to_string(::getpid()), run_dir + "/summary.json", out.str());
  return s;
}

}  // namespace facetrack::app

#include "test_support.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <map>
#include <mutex>
#include <stdexcept>

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace facetrack::test {

namespace {
std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}
}  // namespace

ProcessResult run_facetrack(const std::vector<std::string>& args, int timeout_s) {
  return run_facetrack_under({}, args, timeout_s);
}

ProcessResult run_facetrack_under(const std::vector<std::string>& wrapper, const std::vector<std::string>& args,
                                  int timeout_s) {
  // The camera's data (photos, model) live in the repository's cache unless said otherwise.
  setenv("FACETRACK_DATA", (source_dir() + "/.cache/data").c_str(), 0);
  std::string cmd = "timeout -s KILL " + std::to_string(timeout_s);
  for (const auto& w : wrapper) cmd += " " + quote(w);
  cmd += " " + quote(FACETRACK_BIN);
  for (const auto& a : args) cmd += " " + quote(a);
  cmd += " 2>&1";
  ProcessResult r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) throw std::runtime_error("popen failed");
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string source_dir() { return FACETRACK_SOURCE_DIR; }
std::string config_path(const std::string& name) { return source_dir() + "/config/" + name; }

std::string fresh_dir(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string test = info ? std::string(info->test_suite_name()) + "." + info->name() : "test";
  for (char& c : test)
    if (c == '/') c = '_';
  const auto dir = std::filesystem::temp_directory_path() / "facetrack-tests" / test / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

std::string write_file(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no error";
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string sim_config_with(const std::vector<std::pair<std::string, std::string>>& replacements) {
  std::istringstream in(read_file(config_path("sim.yaml")));
  std::string out, line;
  std::vector<bool> used(replacements.size(), false);
  while (std::getline(in, line)) {
    bool replaced = false;
    for (std::size_t i = 0; i < replacements.size(); ++i) {
      if (!used[i] && line.rfind(replacements[i].first, 0) == 0) {
        if (!replacements[i].second.empty()) out += replacements[i].second + "\n";
        used[i] = replaced = true;
        break;
      }
    }
    if (!replaced) out += line + "\n";
  }
  for (std::size_t i = 0; i < used.size(); ++i)
    if (!used[i]) throw std::runtime_error("sim.yaml has no line starting '" + replacements[i].first + "'");
  // The profile path is relative to the config file; point it at the repository's.
  const std::string rel = "  profile: fastdds_loopback.xml";
  const auto at = out.find(rel);
  if (at != std::string::npos) out.replace(at, rel.size(), "  profile: " + config_path("fastdds_loopback.xml"));
  return out;
}

Csv read_csv(const std::string& path) { return runtime::CsvTable::read(path); }

std::vector<std::string> csv_lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> rows;
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) rows.push_back(line);
  return rows;
}

int test_domain(int slot) {
  static std::mutex mutex;
  static std::map<int, int> held;  // slot -> domain
  std::lock_guard<std::mutex> lock(mutex);
  if (auto it = held.find(slot); it != held.end()) return it->second;
  const std::string dir = "/tmp/facetrack-test-domains";
  ::mkdir(dir.c_str(), 0777);
  for (int id = 1; id <= 232; ++id) {
    bool mine = false;
    for (const auto& [s, d] : held) mine = mine || d == id;
    if (mine) continue;
    const int fd = ::open((dir + "/" + std::to_string(id)).c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0666);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
      held[slot] = id;  // fd stays open: the lock lasts as long as this process
      return id;
    }
    ::close(fd);
  }
  throw std::runtime_error("no free DDS domain id for a test (all 232 held)");
}

int line_of(const std::string& text, const std::string& marker) {
  std::istringstream in(text);
  int n = 0;
  for (std::string line; std::getline(in, line);) {
    ++n;
    if (line.rfind(marker, 0) == 0) return n;
  }
  return -1;
}

std::string domain_setting() { return "domain=" + std::to_string(test_domain()); }

std::string run_config(const std::string& command, const std::string& config, const std::string& name,
                       const std::vector<std::string>& extra) {
  const std::string dir = fresh_dir(name);
  std::vector<std::string> args{command, config, "--run-dir", dir, "--set", domain_setting()};
  for (const auto& e : extra) {
    args.push_back("--set");
    args.push_back(e);
  }
  const ProcessResult r = run_facetrack(args, 300);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("run folder: " + dir), std::string::npos) << r.output;
  return dir;
}

double log_slope(const Csv& cmd, const std::string& column, double from, double to) {
  double n = 0, st = 0, sy = 0, stt = 0, sty = 0;
  for (std::size_t i = 0; i < cmd.rows; ++i) {
    const double t = cmd["stamp_ns"][i] * 1e-9;
    if (t < from || t > to) continue;
    const double y = std::log(std::abs(cmd[column][i]));
    n += 1;
    st += t;
    sy += y;
    stt += t * t;
    sty += t * y;
  }
  if (n < 3) return std::nan("");
  return (n * sty - st * sy) / (n * stt - st * st);
}

double rms(const Csv& cmd, const std::string& column, double from, double to) {
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < cmd.rows; ++i) {
    const double t = cmd["stamp_ns"][i] * 1e-9;
    if (t < from || t > to) continue;
    sum += cmd[column][i] * cmd[column][i];
    ++n;
  }
  return n == 0 ? std::nan("") : std::sqrt(sum / static_cast<double>(n));
}

std::string canonical(std::string field) {
  if (field.size() >= 2 && field.front() == '"' && field.back() == '"') field = field.substr(1, field.size() - 2);
  const bool integer = !field.empty() && field.find_first_not_of("-0123456789") == std::string::npos;
  if (integer) return field;
  char* end = nullptr;
  const double v = std::strtod(field.c_str(), &end);
  if (!field.empty() && end == field.c_str() + field.size()) {
    char text[40];
    std::snprintf(text, sizeof text, "%.17g", v);
    return text;
  }
  return field;
}

std::string canonical_csv_row(const std::string& row) {
  std::string out;
  std::istringstream in(row);
  for (std::string f; std::getline(in, f, ',');) out += canonical(f) + "|";
  return out;
}

std::string canonical_json_row(const std::string& json) {
  std::string out;
  for (std::size_t i = 1; i < json.size() && json[i] != ']';) {
    std::string field;
    if (json[i] == '"') {
      const std::size_t close = json.find('"', i + 1);
      field = json.substr(i, close - i + 1);
      i = close + 1;
    } else {
      const std::size_t end = json.find_first_of(",]", i);
      field = json.substr(i, end - i);
      i = end;
    }
    out += canonical(field) + "|";
    if (i < json.size() && json[i] == ',') ++i;
  }
  return out;
}

std::string node_package(const std::string& name, const std::string& dir) {
  const std::string src = source_dir() + "/tests/outside/" + name;
  const std::string install = "mkdir -p " + dir + " && cp " + src + "/package.json " + src + "/package-lock.json " +
                              src + "/*.mjs " + dir + " && cd " + dir +
                              " && npm ci --no-audit --no-fund --loglevel=error >npm.log 2>&1";
  return std::system(install.c_str()) == 0 ? dir : "";
}

std::string secure_config(const std::string& dir, int domain, const std::string& keystore, const std::string& secure) {
  return write_file(dir, "secure.yaml",
                    "extends: " + config_path("sim.yaml") + "\ndomain: " + std::to_string(domain) +
                        "\ndds:\n  secure: " + secure + "\n  keystore: " + (keystore.empty() ? "\"\"" : keystore) +
                        "\n");
}

std::string make_keystore(const std::string& name, int domain) {
  const std::string dir = fresh_dir(name);
  const std::string keystore = dir + "/keystore";
  const std::string config = secure_config(dir, domain, "", "off");
  for (const auto& args : std::vector<std::vector<std::string>>{{"keystore", "init", keystore},
                                                                {"keystore", "add", keystore},
                                                                {"keystore", "permissions", keystore, config}}) {
    const ProcessResult r = run_facetrack(args);
    EXPECT_EQ(r.exit_code, 0) << r.output;
  }
  return keystore;
}

}  // namespace facetrack::test

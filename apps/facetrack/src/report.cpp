#include "facetrack/app/report.h"

#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <vector>

namespace facetrack::app {
namespace {

std::string read_all(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ReportError(path + ": cannot read (is this a facetrack run folder?)");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A number or a [a, b, c] list from summary.json.
std::vector<double> json_numbers(const std::string& json, const std::string& key, const std::string& file) {
  const std::regex re("\"" + key + "\":\\s*(\\[[^\\]]*\\]|[-+0-9.eE]+)");
  std::smatch m;
  if (!std::regex_search(json, m, re)) throw ReportError(file + ": no \"" + key + "\"");
  std::vector<double> out;
  std::string text = m[1].str();
  for (char& c : text)
    if (c == '[' || c == ']' || c == ',') c = ' ';
  std::istringstream in(text);
  for (double v; in >> v;) out.push_back(v);
  return out;
}

// The first data row's value of `column` in a CSV.
double first_value(const std::string& csv_path, const std::string& column) {
  std::ifstream in(csv_path);
  std::string header, row;
  if (!std::getline(in, header) || !std::getline(in, row)) throw ReportError(csv_path + ": no data rows");
  std::istringstream hs(header), rs(row);
  for (std::string h, v; std::getline(hs, h, ',') && std::getline(rs, v, ',');)
    if (h == column) return std::stod(v);
  throw ReportError(csv_path + ": no column " + column);
}

// Refuses a CSV that gnuplot would plot with gaps: a row of another width than the header, or a
// field that is not a finite number. The error names the file and the line.
void check_csv(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) throw ReportError(path + ": empty");
  std::vector<std::string> header;
  {
    std::stringstream hs(line);
    for (std::string h; std::getline(hs, h, ',');) header.push_back(h);
  }
  for (int n = 2; std::getline(in, line); ++n) {
    const std::string at = path + ":" + std::to_string(n) + ": ";
    std::stringstream rs(line);
    std::size_t column = 0;
    for (std::string v; std::getline(rs, v, ','); ++column) {
      if (column >= header.size())
        throw ReportError(at + "more columns than the header's " + std::to_string(header.size()));
      char* end = nullptr;
      const double x = std::strtod(v.c_str(), &end);
      if (v.empty() || end != v.c_str() + v.size() || !std::isfinite(x))
        throw ReportError(at + header[column] + ": '" + v + "' is not a finite number");
    }
    if (column != header.size())
      throw ReportError(at + std::to_string(column) + " of " + std::to_string(header.size()) +
                        " columns (a row cut short?)");
  }
}

}  // namespace

void write_report(const std::string& run_dir, const std::string& out_dir_arg) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(run_dir)) throw ReportError(run_dir + ": not a folder");
  const std::string summary_path = run_dir + "/summary.json";
  const std::string summary = read_all(summary_path);
  const std::vector<double> rates = json_numbers(summary, "rho_beta", summary_path);
  const double threshold = json_numbers(summary, "si_threshold_px", summary_path).at(0);
  if (rates.size() != 3) throw ReportError(summary_path + ": rho_beta must hold 3 numbers");
  for (const char* f : {"tracking_command", "robot_state", "person_state", "wheel_command"})
    if (!fs::is_regular_file(run_dir + "/" + f + ".csv")) throw ReportError(run_dir + "/" + f + ".csv: missing");
  for (const char* f : {"tracking_command", "robot_state", "person_state", "wheel_command"})
    check_csv(run_dir + "/" + f + ".csv");
  const std::string cmd = run_dir + "/tracking_command.csv";
  const std::array<double, 3> e0{first_value(cmd, "x_e"), first_value(cmd, "y_e"), first_value(cmd, "d_e")};

  const std::string out = out_dir_arg.empty() ? run_dir : out_dir_arg;
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw ReportError(out + ": cannot create: " + ec.message());

  std::ostringstream gp;
  gp.precision(12);
  gp << "set datafile separator ','\n"
     << "set datafile columnheaders\n"
     << "set terminal pngcairo size 960,540 font 'sans,11'\n"
     << "set grid\n"
     << "set key outside right\n"
     << "cmd = '" << cmd << "'\n"
     << "state = '" << run_dir << "/robot_state.csv'\n"
     << "person = '" << run_dir << "/person_state.csv'\n"
     << "wheel = '" << run_dir << "/wheel_command.csv'\n"
     << "t(c) = column(c) / 1e9\n"
     // Trajectories, top view: forward z across, left x up, as the robot sees the floor.
     << "set output '" << out << "/trajectories.png'\n"
     << "set title 'World trajectories (top view)'\n"
     << "set xlabel 'z (m, forward at start)'\n set ylabel 'x (m, left)'\n set size ratio -1\n"
     << "plot state using (column('z')):(column('x')) with lines lw 2 title 'robot', \\\n"
     << "     person using (column('z')):(column('x')) with lines lw 2 title 'person'\n"
     << "set size noratio\n"
     // Errors with (20) dotted.
     << "set output '" << out << "/errors.png'\n"
     << "set title 'Image errors, with the decay of (20) dotted'\n"
     << "set xlabel 't (s)'\n set ylabel 'px'\n";
  const char* names[3] = {"x_e", "y_e", "d_e"};
  gp << "plot ";
  for (int j = 0; j < 3; ++j)
    gp << "cmd using (t('stamp_ns')):(column('" << names[j] << "')) with lines lw 2 lc " << j + 1 << " title '"
       << names[j] << "', \\\n     " << e0[static_cast<std::size_t>(j)] << " * exp(-"
       << rates[static_cast<std::size_t>(j)] << " * x) with lines dt 3 lc " << j + 1 << " title '" << names[j]
       << " (20)'" << (j < 2 ? ", \\\n     " : "\n");
  gp << "set output '" << out << "/commands.png'\n"
     << "set title 'Commands'\n set ylabel 'm/s, rad/s'\n"
     << "plot cmd using (t('stamp_ns')):(column('v')) with lines lw 2 title 'v (m/s)', \\\n"
     << "     cmd using (t('stamp_ns')):(column('w')) with lines lw 2 title 'w (rad/s)', \\\n"
     << "     cmd using (t('stamp_ns')):(column('w_t')) with lines lw 2 title 'w_t (rad/s)'\n"
     << "set output '" << out << "/si.png'\n"
     << "set title 'Singularity index (10)'\n set ylabel 'px'\n set yrange [0:*]\n"
     << "plot cmd using (t('stamp_ns')):(column('si')) with lines lw 2 title 'SI', \\\n"
     << "     " << threshold << " with lines dt 2 lc rgb 'red' title 'si\\_threshold'\n"
     << "set yrange [*:*]\n"
     << "set output '" << out << "/lyapunov.png'\n"
     << "set title 'V (12) and {/Symbol d}f (15)'\n set ylabel 'px^2, px^2/s'\n"
     << "plot wheel using (t('stamp_ns')):(column('lyapunov')) with lines lw 2 title 'V', \\\n"
     << "     wheel using (t('stamp_ns')):(column('delta_f_before')) with lines title '{/Symbol d}f rounded', \\\n"
     << "     wheel using (t('stamp_ns')):(column('delta_f_after')) with lines title '{/Symbol d}f after (18)'\n";

  const std::string script = out + "/report.gp";
  std::ofstream(script) << gp.str();
  const std::string call = "gnuplot '" + script + "' 2>&1";
  FILE* pipe = popen(call.c_str(), "r");
  if (pipe == nullptr) throw ReportError("cannot run gnuplot (apt-get install gnuplot-nox)");
  std::string output;
  char buf[512];
  while (std::fgets(buf, sizeof buf, pipe) != nullptr) output += buf;
  const int status = pclose(pipe);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::string first = output.substr(0, output.find('\n'));
    if (WIFEXITED(status) && WEXITSTATUS(status) == 127) first = "gnuplot not found (apt-get install gnuplot-nox)";
    throw ReportError(script + ": gnuplot failed: " + first);
  }
}

}  // namespace facetrack::app

#include "facetrack/app/report.h"

#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <vector>

#include "facetrack/runtime/csv_table.h"
#include "facetrack/runtime/topics.h"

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

// A topic's file of the run folder, as gnuplot will plot it: every column of the topic there, and
// every row whole and of finite numbers (a gap would plot as a jump). The error names the file
// and the line.
runtime::CsvTable checked_csv(const std::string& run_dir, const std::string& topic) {
  try {
    return runtime::CsvTable::read(run_dir + "/" + topic + ".csv", {runtime::topic_info(topic).columns, true, false});
  } catch (const runtime::CsvError& e) {
    throw ReportError(e.what());
  }
}

}  // namespace

void write_report(const std::string& run_dir, const std::string& out_dir_arg, const ReportLimits& limits) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(run_dir)) throw ReportError(run_dir + ": not a folder");
  const std::string summary_path = run_dir + "/summary.json";
  const std::string summary = read_all(summary_path);
  const std::vector<double> rates = json_numbers(summary, "rho_beta", summary_path);
  const double threshold = json_numbers(summary, "si_threshold_px", summary_path).at(0);
  if (rates.size() != 3) throw ReportError(summary_path + ": rho_beta must hold 3 numbers");
  for (const char* f : {"tracking_command", "robot_state", "person_state", "wheel_command"})
    if (!fs::is_regular_file(run_dir + "/" + f + ".csv")) throw ReportError(run_dir + "/" + f + ".csv: missing");
  checked_csv(run_dir, "wheel_command");
  const runtime::CsvTable person = checked_csv(run_dir, "person_state");
  const runtime::CsvTable cmd = checked_csv(run_dir, "tracking_command");
  for (const runtime::CsvTable* t : {&cmd, &person})
    if (t->rows == 0) throw ReportError(t->path + ": no data rows");
  const std::array<double, 3> e0{cmd["x_e"].front(), cmd["y_e"].front(), cmd["d_e"].front()};

  const runtime::CsvTable state = checked_csv(run_dir, "robot_state");
  if (state.rows == 0) throw ReportError(state.path + ": no data rows");
  const std::string out = out_dir_arg.empty() ? run_dir : out_dir_arg;
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw ReportError(out + ": cannot create: " + ec.message());

  // Time from the first frame: a real-time run's stamps are on the Unix epoch.
  const double t0 = cmd["stamp_ns"].front();
  const double t_end = (cmd["stamp_ns"].back() - t0) * 1e-9;
  std::ostringstream gp;
  gp.precision(12);
  gp << "set datafile separator ','\n"
     << "set datafile columnheaders\n"
     << "set grid\n"
     << "set key outside right top vertical\n"  // beside the data, never over it
     << "cmd = '" << cmd.path << "'\n"
     << "state = '" << state.path << "'\n"
     << "person = '" << person.path << "'\n"
     << "wheel = '" << run_dir << "/wheel_command.csv'\n"
     << "t0 = " << t0 << "\n"
     << "t(c) = (column(c) - t0) / 1e9\n"
     << "set xlabel 't (s)'\n";
  auto terminal = [&gp, &out](const char* name, int height) {
    gp << "set terminal pngcairo size 960," << height << " font 'sans,11'\n"
       << "set output '" << out << "/" << name << ".png'\n";
  };

  // Trajectories, top view: forward z across, left x up, as the robot sees the floor; where each
  // starts (a circle) and ends (a square).
  terminal("trajectories", 620);
  gp << "set title 'World trajectories (top view)'\n"
     << "set xlabel 'z (m, forward at start)'\n set ylabel 'x (m, left)'\n set size ratio -1\n set key below\n"
     << "plot state using (column('z')):(column('x')) with lines lw 2 lc 1 title 'robot', \\\n"
     << "     person using (column('z')):(column('x')) with lines lw 2 lc 2 title 'person', \\\n"
     << "     state every ::0::0 using (column('z')):(column('x')) with points pt 7 ps 1.5 lc 1 title 'start', \\\n"
     << "     state every ::" << state.rows - 1 << "::" << state.rows - 1
     << " using (column('z')):(column('x')) with points pt 5 ps 1.5 lc 1 title 'end', \\\n"
     << "     person every ::0::0 using (column('z')):(column('x')) with points pt 7 ps 1.5 lc 2 notitle, \\\n"
     << "     person every ::" << person.rows - 1 << "::" << person.rows - 1
     << " using (column('z')):(column('x')) with points pt 5 ps 1.5 lc 2 notitle\n"
     << "set size noratio\n set key outside right top vertical\n set xlabel 't (s)'\n"
     << "set xrange [0:" << t_end << "]\n";  // every time axis is the run

  // The controller's modes other than TRACKING, as bands behind every time plot from here on.
  const char* mode_colour[] = {"#bbbbbb", "", "#f4a340", "#f0e040", "#b080e0", "#e05050", "#80c0f0", "#404040"};
  std::set<int> modes_seen;
  {
    const auto& modes = cmd["mode"];
    const auto& stamps = cmd["stamp_ns"];
    int object = 0;
    for (std::size_t i = 0; i < cmd.rows;) {
      const int m = static_cast<int>(modes[i]);
      std::size_t j = i;
      while (j + 1 < cmd.rows && static_cast<int>(modes[j + 1]) == m) ++j;
      if (m >= 0 && m < 8 && m != msg::CONTROLLER_TRACKING) {
        modes_seen.insert(m);
        const double from = (stamps[i] - t0) * 1e-9;
        const double to = j + 1 < cmd.rows ? (stamps[j + 1] - t0) * 1e-9 : (stamps[j] - t0) * 1e-9;
        gp << "set object " << ++object << " rect from first " << from << ", graph 0 to first " << to
           << ", graph 1 behind fc rgb '" << mode_colour[m] << "' fs solid 0.3 noborder\n";
      }
      i = j + 1;
    }
  }
  // The bands' legend, for a plot command: ", keyentry ... title 'HOLD'" per mode seen.
  std::string mode_keys;
  for (const int m : modes_seen)
    mode_keys += std::string(", \\\n     keyentry with boxes fs solid 0.3 noborder fc rgb '") + mode_colour[m] +
                 "' title '" + std::regex_replace(runtime::controller_mode_name(m), std::regex("_"), "\\_") + "'";

  // Errors with (20) dotted, one panel per axis; the same on a log scale, where (20) is a straight
  // line whose slope is the decay rate; and the last quarter of the run, zoomed.
  const char* names[3] = {"x_e", "y_e", "d_e"};
  struct ErrorPlot {
    const char* file;
    const char* title;
    bool log;
    bool zoom;
  };
  for (const ErrorPlot& e :
       {ErrorPlot{"errors", "Image errors, with the decay of (20) dotted", false, false},
        ErrorPlot{"errors_log", "|error| on a log scale: (20) is the straight dotted line", true, false},
        ErrorPlot{"steady_state", "Steady state: the last quarter of the run", false, true}}) {
    terminal(e.file, 900);
    gp << "set multiplot layout 3,1 title '" << e.title << "'\n";
    if (e.log) gp << "set logscale y\n set format y '10^{%T}'\n";
    if (e.zoom) gp << "set xrange [" << 0.75 * t_end << ":" << t_end << "]\n";
    for (int j = 0; j < 3; ++j) {
      const auto k = static_cast<std::size_t>(j);
      const std::string col = std::string("column('") + names[j] + "')";
      gp << "unset title\n set ylabel '" << names[j] << " (px)'\n";
      const auto& values = cmd[names[j]];
      if (e.log && std::none_of(values.begin(), values.end(), [](double v) { return v != 0.0; })) {
        // Nothing to draw on a log scale (the singularity run's x_e): say so in the panel.
        gp << "set yrange [0.1:10]\n"
           << "plot 1 with lines lc rgb '#999999' title '" << names[j] << " is exactly 0 throughout'\n"
           << "set yrange [*:*]\n";
        continue;
      }
      if (e.log) {
        // Down to the smallest error the run reached (or a millionth of its largest), not to
        // where (20) would be by the end: that is 10^-45 px for y_e after 72 s.
        double top = 0.0, least = INFINITY;
        for (const double v : values) {
          top = std::max(top, std::abs(v));
          if (v != 0.0) least = std::min(least, std::abs(v));
        }
        gp << "set yrange [" << std::max(least, top * 1e-6) / 3.0 << ":*]\n";
      }
      gp << "plot cmd using (t('stamp_ns')):(" << (e.log ? "abs(" + col + ")" : col) << ") with lines lw 2 lc " << j + 1
         << " title '" << names[j] << "'";
      if (!e.zoom && e0[k] != 0.0)
        gp << ", \\\n     " << (e.log ? std::abs(e0[k]) : e0[k]) << " * exp(-" << rates[k]
           << " * x) with lines dt 3 lw 2 lc " << j + 1 << " title '(20): rate " << rates[k] << "/s'";
      else if (e.zoom)
        gp << ", \\\n     0 with lines dt 2 lc rgb 'black' title '0'";
      gp << mode_keys << "\n";
      if (e.log) gp << "set yrange [*:*]\n";
    }
    gp << "unset multiplot\n";
    if (e.log) gp << "unset logscale y\n set format y '% h'\n";
    if (e.zoom) gp << "set xrange [0:" << t_end << "]\n";
  }

  // Commands, one axis per unit, each with its limits dashed.
  auto limit_lines = [&limits](std::initializer_list<std::pair<double, const char*>> ls) {
    std::string s;
    if (!limits.known) return s;
    for (const auto& [value, name] : ls) {
      std::ostringstream v;
      v.precision(12);
      v << value;
      s += ", \\\n     " + v.str() + " with lines dt 2 lc rgb 'red' title '" + name + "', \\\n     -" + v.str() +
           " with lines dt 2 lc rgb 'red' notitle";
    }
    return s;
  };
  terminal("commands", 720);
  gp << "set multiplot layout 2,1 title 'Commands (TrackingCommand)" << (limits.known ? ", with their limits" : "")
     << "'\n"
     << "unset title\n set ylabel 'm/s'\n"
     << "plot cmd using (t('stamp_ns')):(column('v')) with lines lw 2 lc 1 title 'v'"
     << limit_lines({{limits.v_max, "±v\\_max"}}) << mode_keys << "\n"
     << "set ylabel 'rad/s'\n"
     << "plot cmd using (t('stamp_ns')):(column('w')) with lines lw 2 lc 2 title 'w', \\\n"
     << "     cmd using (t('stamp_ns')):(column('w_t')) with lines lw 2 lc 3 title 'w_t'"
     << limit_lines({{limits.w_max, "±w\\_max"}, {limits.w_t_max, "±w\\_t\\_max"}}) << mode_keys << "\n"
     << "unset multiplot\n";

  // What the devices are sent: wheel and tilt speeds in whole steps (17)-(18), beside the ideal
  // speeds they quantize; scaled to the speeds, so a step shows (the limits are on commands.png).
  terminal("wheels", 720);
  gp << "set multiplot layout 2,1 title 'Device speeds in whole steps (WheelCommand), and the ideal ones'\n"
     << "unset title\n set ylabel 'm/s'\n"
     << "plot wheel using (t('stamp_ns')):(column('v_left')) with steps lw 2 lc 1 title 'v\\_l', \\\n"
     << "     wheel using (t('stamp_ns')):(column('v_right')) with steps lw 2 lc 2 title 'v\\_r', \\\n"
     << "     wheel using (t('stamp_ns')):(column('v_left_ideal')) with lines dt 3 lc 1 title 'v\\_l ideal', \\\n"
     << "     wheel using (t('stamp_ns')):(column('v_right_ideal')) with lines dt 3 lc 2 title 'v\\_r ideal'"
     << mode_keys << "\n"
     << "set ylabel 'rad/s'\n"
     << "plot wheel using (t('stamp_ns')):(column('w_t')) with steps lw 2 lc 3 title 'w_t', \\\n"
     << "     wheel using (t('stamp_ns')):(column('w_t_ideal')) with lines dt 3 lc 3 title 'w_t ideal'" << mode_keys
     << "\n"
     << "unset multiplot\n";

  terminal("si", 540);
  gp << "set title 'Singularity index (10)'\n set ylabel 'px'\n set yrange [0:*]\n"
     << "plot cmd using (t('stamp_ns')):(column('si')) with lines lw 2 title 'SI', \\\n"
     << "     " << threshold << " with lines dt 2 lc rgb 'red' title 'si\\_threshold'" << mode_keys << "\n"
     << "set yrange [*:*]\n";
  terminal("lyapunov", 540);
  gp << "set title 'V (12) and {/Symbol d}f (15)'\n set ylabel 'px^2, px^2/s'\n"
     << "plot wheel using (t('stamp_ns')):(column('lyapunov')) with lines lw 2 title 'V', \\\n"
     << "     wheel using (t('stamp_ns')):(column('delta_f_before')) with lines title '{/Symbol d}f rounded', \\\n"
     << "     wheel using (t('stamp_ns')):(column('delta_f_after')) with lines title '{/Symbol d}f after (18)'"
     << mode_keys << "\n";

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
    // gnuplot's error names the script's line; warnings before it say less.
    std::string first = output.substr(0, output.find('\n'));
    std::istringstream lines(output);
    for (std::string l; std::getline(lines, l);)
      if (l.find("\" line ") != std::string::npos) {
        first = l.substr(l.find("\" line ") + 2);
        break;
      }
    if (WIFEXITED(status) && WEXITSTATUS(status) == 127) first = "gnuplot not found (apt-get install gnuplot-nox)";
    throw ReportError(script + ": gnuplot failed: " + first);
  }
}

}  // namespace facetrack::app

// facetrack report RUN_DIR: a run folder's CSVs drawn as PNG plots by gnuplot.
//
// Inputs:  a run folder (summary.json and the topic CSVs).
// Outputs: <out>/trajectories.png (robot and person, top view, with start and end marked),
//          errors.png (x_e, y_e, d_e, a panel each, with the decay of (20) dotted), errors_log.png
//          (|error| on a log scale, where (20) is a line whose slope is its rate), steady_state.png
//          (the last quarter of the run, zoomed: a limit cycle of a fraction of a pixel shows),
//          commands.png (v in m/s, w and w_t in rad/s, with their limits when known), wheels.png
//          (wheel and tilt speeds in whole steps (17)-(18) beside the ideal ones, scaled to them), si.png (SI (10)
//          and its threshold), lyapunov.png (V (12) and δf (15) before and after the robust law),
//          and the gnuplot script that drew them (report.gp). Every time plot shows the
//          controller's modes other than TRACKING as coloured bands, and time from the first frame.
#pragma once

#include <stdexcept>
#include <string>

namespace facetrack::app {

class ReportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The limits a run's commands keep to, from its deployment (`report --config`); unknown: not drawn.
struct ReportLimits {
  bool known = false;
  double v_max = 0, w_max = 0, w_t_max = 0;  // TrackingCommand: m/s, rad/s, rad/s
};

// Writes the plots into `out_dir` (the run folder when empty). Throws ReportError naming the path.
void write_report(const std::string& run_dir, const std::string& out_dir, const ReportLimits& limits = {});

}  // namespace facetrack::app

// facetrack report RUN_DIR: a run folder's CSVs drawn as PNG plots by gnuplot.
//
// Inputs:  a run folder (summary.json and the topic CSVs).
// Outputs: <out>/trajectories.png (robot and person, top view), errors.png (x_e, y_e, d_e with
//          the decay of (20) dotted), commands.png (v, w, w_t), si.png (SI (10) and its threshold),
//          lyapunov.png (V (12) and δf (15) before and after the robust law), and the gnuplot
//          script that drew them (report.gp).
#pragma once

#include <stdexcept>
#include <string>

namespace facetrack::app {

class ReportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Writes the plots into `out_dir` (the run folder when empty). Throws ReportError naming the path.
void write_report(const std::string& run_dir, const std::string& out_dir);

}  // namespace facetrack::app

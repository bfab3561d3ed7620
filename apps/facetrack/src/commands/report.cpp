// facetrack report: a run folder's plots.
#include <iostream>

#include "facetrack/app/cli.h"
#include "facetrack/app/report.h"

namespace facetrack::app {

namespace {
const char* kUsage =
    "usage: facetrack report RUN_DIR [--out DIR]\n"
    "\n"
    "Draws the run folder's trajectories, errors with the decay of (20), commands, SI, and V and\n"
    "δf as PNG files (with gnuplot), into RUN_DIR or --out DIR.\n"
    "\n"
    "options:\n"
    "  --out DIR           write the plots here\n"
    "  -h, --help          show this text\n";
}  // namespace

int report_main(const std::vector<std::string>& args) {
  std::string run_dir, out_dir;
  if (!Options("report", kUsage, args).positional("RUN_DIR", run_dir).value("--out", out_dir).parse()) return 0;
  try {
    write_report(run_dir, out_dir);
  } catch (const ReportError& e) {
    std::cerr << "facetrack: " << e.what() << "\n";
    return 2;
  }
  std::cout << "report: " << (out_dir.empty() ? run_dir : out_dir)
            << "/{trajectories,errors,commands,si,lyapunov}.png\n";
  return 0;
}

}  // namespace facetrack::app

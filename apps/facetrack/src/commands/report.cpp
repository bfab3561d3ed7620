// facetrack report: a run folder's plots.
#include <iostream>

#include "facetrack/app/cli.h"
#include "facetrack/app/deployment.h"
#include "facetrack/app/report.h"

namespace facetrack::app {

namespace {
const char* kUsage =
    "usage: facetrack report RUN_DIR [--out DIR] [--config CONFIG [--set KEY=VALUE]...]\n"
    "\n"
    "Draws the run folder's trajectories, errors with the decay of (20) (also on a log scale, and\n"
    "the steady state zoomed), commands, device steps, SI, and V and δf as PNG files (with\n"
    "gnuplot), into RUN_DIR or --out DIR. The controller's modes are bands on every time plot.\n"
    "\n"
    "options:\n"
    "  --out DIR           write the plots here\n"
    "  --config CONFIG     the deployment the run used: its limits are drawn\n"
    "  --set KEY=VALUE     an override the run used (VALUE is YAML)\n"
    "  -h, --help          show this text\n";
}  // namespace

int report_main(const std::vector<std::string>& args) {
  std::string run_dir, out_dir, config;
  std::vector<std::string> overrides;
  if (!Options("report", kUsage, args)
           .positional("RUN_DIR", run_dir)
           .value("--out", out_dir)
           .value("--config", config)
           .repeated("--set", overrides)
           .parse())
    return 0;
  if (!overrides.empty() && config.empty()) throw UsageError{"--set: only with --config"};
  ReportLimits limits;
  if (!config.empty()) {
    // Refused as `run` refuses it (ConfigError, one line), before anything is drawn.
    try {
      const Deployment d = load_deployment(config, overrides);
      limits = {true, d.controller.limits.v_max, d.controller.limits.w_max, d.controller.limits.w_t_max};
    } catch (const config::ConfigError& e) {
      std::cerr << "facetrack: " << e.what() << "\n";
      return 2;
    }
  }
  try {
    write_report(run_dir, out_dir, limits);
  } catch (const ReportError& e) {
    std::cerr << "facetrack: " << e.what() << "\n";
    return 2;
  }
  std::cout << "report: " << (out_dir.empty() ? run_dir : out_dir)
            << "/{trajectories,errors,errors_log,steady_state,commands,wheels,si,lyapunov}.png\n";
  return 0;
}

}  // namespace facetrack::app

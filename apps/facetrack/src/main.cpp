// facetrack: the face-tracking robot program.
//   facetrack run CONFIG [--only NAME]   all components in one process, or one of them
//   facetrack launch CONFIG              one process per component
// Exit codes: 0 done, 1 a component failed, 2 bad command line or config.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <unistd.h>

#include "facetrack/app/deployment.h"
#include "facetrack/app/report.h"
#include "facetrack/base_tilt_driver/serial.h"
#include "facetrack/camera_face_detector/blazeface.h"
#include "facetrack/camera_face_detector/cascade.h"

#include <cstdlib>
#include "facetrack/emulators/create2_emulator.h"
#include "facetrack/emulators/dynamixel_emulator.h"

#include <csignal>
#include <memory>
#include "facetrack/app/runner.h"
#include "facetrack/runtime/config_reader.h"

namespace {

using facetrack::app::Deployment;

const char* kUsage =
    "usage: facetrack <command> [options]\n"
    "\n"
    "commands:\n"
    "  run CONFIG       run the components of CONFIG (all in this process, or --only one)\n"
    "  launch CONFIG    run each component of CONFIG in its own process\n"
    "  report RUN_DIR   draw a run folder's plots (PNG, with gnuplot)\n"
    "  emulate DEVICE   play a create2 base or a dynamixel servo on a pseudo-terminal\n"
    "  detect INPUT     find faces in an image, image list or video\n"
    "  help             show this text\n"
    "\n"
    "Run 'facetrack <command> --help' for a command's options.\n";

const char* kRunUsage =
    "usage: facetrack run CONFIG [--only NAME] [--run-dir DIR] [--set KEY=VALUE]...\n"
    "\n"
    "Runs every component of the deployment CONFIG in this process (composed mode), or only the\n"
    "component NAME (multi-process mode: start the others elsewhere with the same CONFIG).\n"
    "\n"
    "options:\n"
    "  --only NAME         camera_face_detector, tracking_controller, quantizer_robust_law or\n"
    "                      base_tilt_driver\n"
    "  --run-dir DIR       write the run folder here instead of a new folder under run_root\n"
    "  --view              show the camera's frames with the overlay (needs a display)\n"
    "  --record-video FILE write the overlay to FILE (.avi)\n"
    "  --set KEY=VALUE     override a config value, e.g. --set domain=7 or\n"
    "                      --set components.quantizer_robust_law.mode=none (VALUE is YAML)\n"
    "  -h, --help          show this text\n";

const char* kReportUsage =
    "usage: facetrack report RUN_DIR [--out DIR]\n"
    "\n"
    "Draws the run folder's trajectories, errors with the decay of (20), commands, SI, and V and\n"
    "δf as PNG files (with gnuplot), into RUN_DIR or --out DIR.\n"
    "\n"
    "options:\n"
    "  --out DIR           write the plots here\n"
    "  -h, --help          show this text\n";

const char* kEmulateUsage =
    "usage: facetrack emulate create2|dynamixel [--link PATH]\n"
    "\n"
    "Plays an iRobot Create 2 base or a Dynamixel X-series servo on a pseudo-terminal, so the\n"
    "create2 and dynamixel backends can run without hardware. Prints the port, then serves it\n"
    "until SIGINT or SIGTERM. config/scenarios/emulated.yaml uses the default links.\n"
    "\n"
    "options:\n"
    "  --link PATH         a symlink to the port (default /tmp/facetrack-create2 or\n"
    "                      /tmp/facetrack-dynamixel)\n"
    "  -h, --help          show this text\n";

const char* kDetectUsage =
    "usage: facetrack detect INPUT [--detector haar|lbp|blazeface] [--cascade FILE] [--model FILE]\n"
    "                        [--track] [--json]\n"
    "\n"
    "Runs a face detector over INPUT (an image, a comma-separated list of images, or a video) and\n"
    "prints one line per frame (boxes in px, scores, and the time per frame) and a summary.\n"
    "\n"
    "options:\n"
    "  --detector NAME     haar (default) or lbp (OpenCV's frontal-face cascades, opencv-data), or\n"
    "                      blazeface (MediaPipe's model, fetched by scripts/fetch-data)\n"
    "  --cascade FILE      the cascade file instead of the installed one\n"
    "  --model FILE        the BlazeFace .onnx; by default the front model, and the back one\n"
    "                      (better at small faces) on frames where the front one finds none, as\n"
    "                      the camera participant does (both in $FACETRACK_DATA)\n"
    "  --track             follow one face with the tracker (flow, sticky id): each line\n"
    "                      holds the tracked face and its track id\n"
    "  --json              JSON lines\n"
    "  -h, --help          show this text\n";

const char* kLaunchUsage =
    "usage: facetrack launch CONFIG [--run-dir DIR] [--set KEY=VALUE]...\n"
    "\n"
    "Starts one process per component ('facetrack run CONFIG --only NAME'), prefixes each output\n"
    "line with the component's name, stops them all on SIGINT or SIGTERM, and exits non-zero if\n"
    "one of them fails.\n"
    "\n"
    "options:\n"
    "  --run-dir DIR       write the run folder here instead of a new folder under run_root\n"
    "  --set KEY=VALUE     override a config value (VALUE is YAML)\n"
    "  -h, --help          show this text\n";

struct UsageError {
  std::string message;
};

struct Args {
  std::string command;
  std::string config;
  std::optional<std::string> only;
  std::string run_dir;
  std::string out_dir;
  std::string detector = "haar";
  std::string cascade;
  bool json = false;
  bool track = false;
  std::vector<std::string> overrides;
  bool help = false;
};

Args parse(int argc, char** argv) {
  Args a;
  if (argc < 2) throw UsageError{"missing command (see facetrack --help)"};
  a.command = argv[1];
  if (a.command == "-h" || a.command == "--help" || a.command == "help") {
    a.command = "help";
    return a;
  }
  if (a.command != "run" && a.command != "launch" && a.command != "report" && a.command != "emulate" &&
      a.command != "detect")
    throw UsageError{"unknown command '" + a.command + "' (see facetrack --help)"};
  for (int i = 2; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&](const char* opt) {
      if (i + 1 >= argc) throw UsageError{std::string(opt) + " needs a value"};
      return std::string(argv[++i]);
    };
    if (arg == "-h" || arg == "--help") {
      a.help = true;
    } else if (arg == "--only" && a.command == "run") {
      a.only = value("--only");
      bool known = false;
      for (const auto& e : facetrack::app::registry()) known = known || e.name == *a.only;
      if (!known)
        throw UsageError{"--only: unknown component '" + *a.only + "' (" +
                         facetrack::app::component_list() + ")"};
    } else if (arg == "--detector" && a.command == "detect") {
      a.detector = value("--detector");
    } else if ((arg == "--cascade" || arg == "--model") && a.command == "detect") {
      a.cascade = value(arg.c_str());
    } else if (arg == "--json" && a.command == "detect") {
      a.json = true;
    } else if (arg == "--track" && a.command == "detect") {
      a.track = true;
    } else if (arg == "--link" && a.command == "emulate") {
      a.out_dir = value("--link");
    } else if (arg == "--out" && a.command == "report") {
      a.out_dir = value("--out");
    } else if (arg == "--run-dir" && (a.command == "run" || a.command == "launch")) {
      a.run_dir = value("--run-dir");
    } else if (arg == "--view" && (a.command == "run" || a.command == "launch")) {
      a.overrides.push_back("components.camera_face_detector.view=true");
    } else if (arg == "--record-video" && (a.command == "run" || a.command == "launch")) {
      a.overrides.push_back("components.camera_face_detector.record_video=" + value("--record-video"));
    } else if (arg == "--set" && (a.command == "run" || a.command == "launch")) {
      a.overrides.push_back(value("--set"));
    } else if (!arg.empty() && arg[0] == '-') {
      throw UsageError{"unknown option '" + arg + "' (see facetrack " + a.command + " --help)"};
    } else if (a.config.empty()) {
      a.config = arg;
    } else {
      throw UsageError{"unexpected argument '" + arg + "' (see facetrack " + a.command + " --help)"};
    }
  }
  if (!a.help && a.config.empty())
    throw UsageError{std::string("missing ") +
                     (a.command == "report" ? "RUN_DIR" : a.command == "emulate" ? "DEVICE" : a.command == "detect" ? "INPUT" : "CONFIG") +
                     " (see facetrack " + a.command + " --help)"};
  return a;
}

// Offline detection: one line per frame and a summary.
int detect(const Args& a) {
  namespace cf = facetrack::camera_face_detector;
  std::unique_ptr<cf::FaceDetector> detector, second;
  std::unique_ptr<cf::FileSource> source;
  try {
    if (a.detector == "blazeface") {
      const char* env = std::getenv("FACETRACK_DATA");
      const std::string data = env ? env : ".cache/data";
      detector = std::make_unique<cf::BlazeFaceDetector>(cf::BlazeFaceConfig{
          !a.cascade.empty() ? a.cascade : data + "/face_detection_front_128x128_barracuda.onnx"});
      if (a.cascade.empty())
        second = std::make_unique<cf::BlazeFaceDetector>(
            cf::BlazeFaceConfig{data + "/face_detection_back_256x256_barracuda.onnx"});
    } else {
      detector = std::make_unique<cf::CascadeDetector>(a.detector, a.cascade);
    }
    source = std::make_unique<cf::FileSource>(a.config, false);
  } catch (const std::exception& e) {
    std::cerr << "facetrack: " << e.what() << "\n";
    return 2;
  }
  cf::Frame frame;
  std::vector<cf::FaceBox> faces;
  std::uint64_t frames = 0, with_face = 0, switches = 0;
  std::int32_t last_id = -1;
  double total_ms = 0.0;
  cf::FirstOfDetector full(*detector, second ? *second : *detector);
  cf::FaceTracker tracker(cf::TrackerConfig{}, full, *detector);
  while (source->next(frame)) {
    const auto t0 = std::chrono::steady_clock::now();
    std::int32_t id = -1;
    if (a.track) {
      const cf::TrackResult r = tracker.update(frame.image, frame.seq / 30.0);
      faces.clear();
      if (r.measured) faces.push_back(r.box);
      id = r.measured ? r.track_id : -1;
      if (r.tracking && last_id >= 0 && r.track_id != last_id) ++switches;
      if (r.tracking) last_id = r.track_id;
    } else {
      full.detect(frame.image, faces);
    }
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    total_ms += ms;
    ++frames;
    if (!faces.empty()) ++with_face;
    if (a.json) {
      std::printf("{\"frame\": %u, \"ms\": %.3f, \"track_id\": %d, \"faces\": [", frame.seq, ms, id);
      for (std::size_t i = 0; i < faces.size(); ++i)
        std::printf("%s{\"left\": %.1f, \"top\": %.1f, \"width\": %.1f, \"height\": %.1f, \"score\": %.3f}",
                    i ? ", " : "", faces[i].left, faces[i].top, faces[i].width, faces[i].height, faces[i].confidence);
      std::printf("]}\n");
    } else {
      std::printf("frame %u: %zu face(s) in %.2f ms\n", frame.seq, faces.size(), ms);
    }
  }
  if (a.json)
    std::printf("{\"summary\": {\"detector\": \"%s\", \"frames\": %llu, \"frames_with_face\": %llu, \"mean_ms\": %.3f, "
                "\"track_switches\": %llu}}\n",
                a.detector.c_str(), static_cast<unsigned long long>(frames), static_cast<unsigned long long>(with_face),
                frames ? total_ms / static_cast<double>(frames) : 0.0, static_cast<unsigned long long>(switches));
  else
    std::printf("summary: %s, %llu frames, a face in %llu, %.2f ms per frame\n", a.detector.c_str(),
                static_cast<unsigned long long>(frames), static_cast<unsigned long long>(with_face),
                frames ? total_ms / static_cast<double>(frames) : 0.0);
  return 0;
}

// Serves one emulated device until SIGINT or SIGTERM.
int emulate(const std::string& device, const std::string& link_arg) {
  if (device != "create2" && device != "dynamixel") {
    std::cerr << "facetrack: emulate: unknown device '" << device << "' (create2, dynamixel)\n";
    return 2;
  }
  const std::string link = link_arg.empty() ? "/tmp/facetrack-" + device : link_arg;
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  try {
    std::unique_ptr<facetrack::emulators::Create2Emulator> base;
    std::unique_ptr<facetrack::emulators::DynamixelEmulator> servo;
    if (device == "create2")
      base = std::make_unique<facetrack::emulators::Create2Emulator>(link);
    else
      servo = std::make_unique<facetrack::emulators::DynamixelEmulator>(1, link);
    std::cout << "emulating " << device << " on " << link << " (SIGINT to stop)\n" << std::flush;
    int sig = 0;
    sigwait(&set, &sig);
  } catch (const std::exception& e) {
    std::cerr << "facetrack: emulate " << device << ": " << e.what() << "\n";
    return 1;
  }
  return 0;
}

std::string self_exe(const char* argv0) {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return argv0;
  buf[n] = '\0';
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  try {
    args = parse(argc, argv);
  } catch (const UsageError& e) {
    std::cerr << "facetrack: " << e.message << "\n";
    return 2;
  }
  if (args.command == "help") {
    std::cout << kUsage;
    return 0;
  }
  if (args.help) {
    std::cout << (args.command == "run"      ? kRunUsage
                  : args.command == "report" ? kReportUsage
                  : args.command == "emulate" ? kEmulateUsage
                  : args.command == "detect" ? kDetectUsage
                                              : kLaunchUsage);
    return 0;
  }
  if (args.command == "emulate") return emulate(args.config, args.out_dir);
  if (args.command == "detect") return detect(args);
  if (args.command == "report") {
    try {
      facetrack::app::write_report(args.config, args.out_dir);
    } catch (const facetrack::app::ReportError& e) {
      std::cerr << "facetrack: " << e.what() << "\n";
      return 2;
    }
    std::cout << "report: " << (args.out_dir.empty() ? args.config : args.out_dir)
              << "/{trajectories,errors,commands,si,lyapunov}.png\n";
    return 0;
  }

  Deployment d;
  try {
    d = facetrack::app::load_deployment(args.config, args.overrides);
  } catch (const facetrack::config::ConfigError& e) {
    std::cerr << "facetrack: " << e.what() << "\n";
    return 2;
  }

  try {
    const bool top = !args.only.has_value();
    const std::string run_dir = facetrack::app::make_run_dir(d, args.run_dir);
    if (top) std::cout << "run folder: " << run_dir << "\n" << std::flush;
    const auto start = std::chrono::steady_clock::now();
    int code = 0;
    std::string mode;
    if (args.command == "launch") {
      code = facetrack::app::launch(d, run_dir, self_exe(argv[0]));
      mode = "launch";
    } else {
      code = facetrack::app::run_components(d, run_dir, args.only);
      mode = "composed";
    }
    if (top) {
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const auto s = facetrack::app::write_summary(d, run_dir, mode, wall);
      std::printf("summary: %s, %llu frames, %.2f s simulated in %.2f s wall; final |x_e| %.4f "
                  "|y_e| %.4f |d_e| %.4f px; min SI %.1f px; final mode %s\n",
                  mode.c_str(), static_cast<unsigned long long>(s.frames), s.sim_time, s.wall_time,
                  s.x_e, s.y_e, s.d_e, s.min_si, s.final_mode.c_str());
      std::printf("summary file: %s/summary.json\n", run_dir.c_str());
    }
    return code;
  } catch (const facetrack::base_tilt_driver::SerialError& e) {
    // A missing port, a wrong baud rate, a servo that does not answer: nothing was started.
    std::cerr << "facetrack: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "facetrack: " << e.what() << "\n";
    return 1;
  }
}

// facetrack emulate: a Create 2 base or a Dynamixel servo on a pseudo-terminal.
#include <csignal>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>

#include "facetrack/app/cli.h"
#include "facetrack/emulators/emulator.h"
#include "facetrack/emulators/pty.h"

namespace facetrack::app {

namespace {
const char* kUsage =
    "usage: facetrack emulate DEVICE [--link PATH] [--log FILE]\n"
    "\n"
    "Plays DEVICE, an iRobot Create 2 base (create2) or a Dynamixel X-series servo (dynamixel),\n"
    "on a pseudo-terminal, so its backend can run without hardware. Prints the port, then serves it\n"
    "until SIGINT or SIGTERM. config/scenarios/emulated.yaml uses the default links.\n"
    "\n"
    "options:\n"
    "  --link PATH         a symlink to the port (default /tmp/facetrack-create2 or\n"
    "                      /tmp/facetrack-dynamixel)\n"
    "  --log FILE          on stopping, write what the device received to FILE as CSV (create2:\n"
    "                      each Drive Direct's arrival time on the system clock, and its speeds)\n"
    "  -h, --help          show this text\n";
}  // namespace

int emulate_main(const std::vector<std::string>& args) {
  std::string device, link, log;
  if (!Options("emulate", kUsage, args).positional("DEVICE", device).value("--link", link).value("--log", log).parse())
    return 0;
  const auto& registry = emulators::EmulatorRegistry::instance();
  bool known = false;
  std::string names;
  for (const auto& n : registry.names()) {
    known = known || n == device;
    names += (names.empty() ? "" : ", ") + n;
  }
  if (!known) {
    std::cerr << "facetrack: emulate: unknown device '" << device << "' (" << names << ")\n";
    return 2;
  }
  if (link.empty()) link = "/tmp/facetrack-" + device;
  // The log file is opened now, so a bad path is refused before anything is emulated.
  std::ofstream log_file;
  if (!log.empty()) {
    if (device != "create2") {
      std::cerr << "facetrack: emulate " << device << ": --log: this device logs nothing (create2 does)\n";
      return 2;
    }
    log_file.open(log);
    if (!log_file) {
      std::cerr << "facetrack: emulate " << device << ": --log " << log << ": cannot write\n";
      return 2;
    }
  }
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  try {
    const std::unique_ptr<emulators::Emulator> emulator = registry.make(device, link);
    std::cout << "emulating " << device << " on " << link << " (SIGINT to stop)\n" << std::flush;
    int sig = 0;
    sigwait(&set, &sig);
    if (!log.empty()) {
      log_file << emulator->log_csv();
      if (!log_file.flush()) {
        std::cerr << "facetrack: emulate " << device << ": --log " << log << ": cannot write\n";
        return 1;
      }
    }
  } catch (const emulators::LinkRefused& e) {
    std::cerr << "facetrack: emulate " << device << ": --link " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "facetrack: emulate " << device << ": " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace facetrack::app

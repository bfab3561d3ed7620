// facetrack emulate: a Create 2 base or a Dynamixel servo on a pseudo-terminal.
#include <csignal>
#include <iostream>
#include <memory>

#include "facetrack/app/cli.h"
#include "facetrack/emulators/create2_emulator.h"
#include "facetrack/emulators/dynamixel_emulator.h"

namespace facetrack::app {

namespace {
const char* kUsage =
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
}  // namespace

int emulate_main(const std::vector<std::string>& args) {
  std::string device, link;
  if (!Options("emulate", kUsage, args).positional("DEVICE", device).value("--link", link).parse()) return 0;
  if (device != "create2" && device != "dynamixel") {
    std::cerr << "facetrack: emulate: unknown device '" << device << "' (create2, dynamixel)\n";
    return 2;
  }
  if (link.empty()) link = "/tmp/facetrack-" + device;
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  try {
    std::unique_ptr<emulators::Create2Emulator> base;
    std::unique_ptr<emulators::DynamixelEmulator> servo;
    if (device == "create2")
      base = std::make_unique<emulators::Create2Emulator>(link);
    else
      servo = std::make_unique<emulators::DynamixelEmulator>(1, link);
    std::cout << "emulating " << device << " on " << link << " (SIGINT to stop)\n" << std::flush;
    int sig = 0;
    sigwait(&set, &sig);
  } catch (const std::exception& e) {
    std::cerr << "facetrack: emulate " << device << ": " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace facetrack::app

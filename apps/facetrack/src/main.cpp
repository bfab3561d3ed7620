// facetrack: the face-tracking robot program. `facetrack help` lists the commands (commands.cpp).
// Exit codes: 0 done, 1 a component failed, 2 bad input (command line, config, files), 3 data lost
// (a write failed: the files named are incomplete; cli.h, kExitDataLost).
#include <csignal>
#include <iostream>
#include <string>
#include <vector>

#include "facetrack/app/cli.h"

namespace {

void print_help() {
  std::cout << "usage: facetrack <command> [options]\n\ncommands:\n";
  for (const auto& c : facetrack::app::commands()) {
    std::string name = c.name;
    name.resize(16, ' ');
    std::cout << "  " << name << " " << c.summary << "\n";
  }
  std::cout << "  help             show this text\n\nRun 'facetrack <command> --help' for a command's options.\n";
}

}  // namespace

int main(int argc, char** argv) {
  using facetrack::app::UsageError;
  // A closed stdout (`| head`, a dropped ssh session, a closed tee) must never kill a process that
  // drives a robot: writes to it fail instead, and the run goes on to its clean stop.
  std::signal(SIGPIPE, SIG_IGN);
  try {
    if (argc < 2) throw UsageError{"missing command (see facetrack --help)"};
    const std::string name = argv[1];
    if (name == "-h" || name == "--help" || name == "help") {
      print_help();
      return 0;
    }
    for (const auto& c : facetrack::app::commands()) {
      if (name != c.name) continue;
      return c.main(std::vector<std::string>(argv + 2, argv + argc));
    }
    throw UsageError{"unknown command '" + name + "' (see facetrack --help)"};
  } catch (const UsageError& e) {
    std::cerr << "facetrack: " << e.message << "\n";
    return 2;
  } catch (const std::exception& e) {
    // The last line of defence: each command refuses its own bad input with a line of its own;
    // anything that still escapes is one line and exit 1, never an abort.
    std::cerr << "facetrack: " << e.what() << "\n";
    return 1;
  }
}

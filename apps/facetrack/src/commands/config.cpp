// facetrack config show: the fully resolved deployment, as YAML that reads back the same.
#include <iostream>

#include "facetrack/app/cli.h"
#include "facetrack/app/deployment.h"
#include "facetrack/runtime/config_reader.h"

namespace facetrack::app {

namespace {
const char* kUsage =
    "usage: facetrack config show CONFIG [--set KEY=VALUE]...\n"
    "\n"
    "Prints CONFIG fully resolved (extends: files merged, --set applied, defaults filled in) as\n"
    "YAML: every key with its value, and its unit and rule as a comment. Feeding the output back\n"
    "to facetrack gives the same config.\n"
    "\n"
    "options:\n"
    "  --set KEY=VALUE     override a config value (VALUE is YAML)\n"
    "  -h, --help          show this text\n";
}  // namespace

int config_main(const std::vector<std::string>& args) {
  if (!args.empty() && args[0] != "show" && args[0] != "-h" && args[0] != "--help")
    throw UsageError{"config: unknown action '" + args[0] + "' (show)"};
  std::string file;
  std::vector<std::string> overrides;
  const std::vector<std::string> rest(args.empty() ? args.begin() : args.begin() + (args[0] == "show"), args.end());
  if (!Options("config show", kUsage, rest).positional("CONFIG", file).repeated("--set", overrides).parse()) return 0;
  try {
    const Deployment d = load_deployment(file, overrides);
    std::cout << "# facetrack config show " << file << ": every key, resolved\n";
    print_deployment(std::cout, d);
  } catch (const config::ConfigError& e) {
    std::cerr << "facetrack: " << e.what() << "\n";
    return 2;
  }
  return 0;
}

}  // namespace facetrack::app

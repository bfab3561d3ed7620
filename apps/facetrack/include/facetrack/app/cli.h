// The command line: one table of subcommands (commands.cpp), and the option parser each
// subcommand uses for its own options. Every refusal is one line and exit code 2.
//
// Inputs:  argv. Outputs: the exit code (0 done, 1 a component failed, 2 bad command line or
// config, 3 data lost: kExitDataLost).
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace facetrack::app {

// A write failed (a full disk, EIO, a read-only filesystem): the run went on, or the recording
// ended, but the files named on stderr (and in summary.json's incomplete_files) are incomplete.
constexpr int kExitDataLost = 3;

struct UsageError {
  std::string message;
};

struct Command {
  const char* name;
  const char* summary;  // one line for `facetrack help`
  // args: what follows the command name. Throws UsageError for a bad command line.
  int (*main)(const std::vector<std::string>& args);
};
const std::vector<Command>& commands();

// Options of one command: declare them, then parse(). Refuses unknown options, missing or empty
// values (`--run-dir ""` would silently mean the default), extra and missing positional arguments
// with the messages the tests read.
class Options {
 public:
  // `usage` is printed for -h or --help.
  Options(std::string command, const char* usage, std::vector<std::string> args)
      : command_(std::move(command)), usage_(usage), args_(std::move(args)) {}
  Options& flag(const char* name, bool& out);
  Options& value(const char* name, std::string& out);
  Options& value(const char* name, std::optional<std::string>& out);
  // Each occurrence appends `prefix + value` (e.g. a --set override).
  Options& repeated(const char* name, std::vector<std::string>& out, const std::string& prefix = "");
  // The one positional argument, called `what` (CONFIG, RUN_DIR, ...) in messages.
  Options& positional(const char* what, std::string& out);
  // False when --help was given: the usage is printed, and the command exits 0.
  bool parse();

 private:
  struct Option {
    std::string name;
    bool* flag = nullptr;
    std::string* value = nullptr;
    std::optional<std::string>* optional = nullptr;
    std::vector<std::string>* list = nullptr;
    std::string prefix;
  };
  std::string command_;
  const char* usage_;
  std::vector<std::string> args_;
  std::vector<Option> options_;
  const char* positional_name_ = nullptr;
  std::string* positional_ = nullptr;
};

// The command subroutines, one file each under src/commands/.
int run_main(const std::vector<std::string>& args);
int launch_main(const std::vector<std::string>& args);
int report_main(const std::vector<std::string>& args);
int emulate_main(const std::vector<std::string>& args);
int detect_main(const std::vector<std::string>& args);
int config_main(const std::vector<std::string>& args);
int keystore_main(const std::vector<std::string>& args);

// The items of a comma-separated list given to `option` ("--only"): refused (UsageError) when one
// is empty ("a,", ",a", "a,,b") or named twice, since either would be taken as something else.
std::vector<std::string> split_list(const std::string& option, const std::string& text);

// The path of this program (for launch's children).
std::string self_exe();

}  // namespace facetrack::app

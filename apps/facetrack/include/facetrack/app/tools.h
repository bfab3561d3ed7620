// The topic tools: facetrack topics, echo, hz and status (src/commands/tools.cpp).
//
// Inputs:  a DDS domain (--domain), a Fast DDS profiles file (--profile), a robot (--robot), a
//          discovery timeout (--timeout, s), a secure deployment's keystore (--keystore).
// Outputs: text on stdout. Exit 0 done, 1 nothing found within the timeout, 2 bad input.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "facetrack/app/deployment.h"
#include "facetrack/runtime/dds.h"

namespace facetrack::app {

// Nothing to show within the timeout: one line, exit 1.
class NothingFound : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// SIGINT and SIGTERM end a tool cleanly (what it has is printed or saved): after
// catch_interrupts(), interrupt_requested() says whether one came.
void catch_interrupts();
bool interrupt_requested();

// The profiles file a tool uses without --profile: $FACETRACK_PROFILE, else the repository's
// config/fastdds_loopback.xml.
std::string default_profile_file();

// `text` as seconds within [low, high]; UsageError "<option>: must be a number of seconds from
// <low> to <high>, got '<text>'" otherwise.
double seconds_of(const std::string& option, const std::string& text, double low, double high);

// A tool joins a secure deployment with the keystore's "tools" identity (the bridge with its
// own, "bridge"), which may only read. Checks it first (security::check), for dds.domain and
// `robot` ("": any); throws UsageError naming --keystore and the file.
void use_keystore(runtime::DdsSettings& dds, const std::string& keystore, const std::string& robot,
                  const std::string& identity = "tools");

// CONFIG's deployment, for a tool that joins it (record, bridge): loaded and checked, and its
// RunContext, with `identity` from `keystore` when it is given or dds.secure is on (CONFIG's
// dds.keystore). A ConfigError is printed as one line and nothing comes back: exit 2.
struct Joined {
  Deployment deployment;
  runtime::RunContext ctx;
};
std::optional<Joined> join_deployment(const std::string& config, const std::vector<std::string>& overrides,
                                      std::string keystore, const std::string& identity);

int topics_main(const std::vector<std::string>& args);
int echo_main(const std::vector<std::string>& args);
int hz_main(const std::vector<std::string>& args);
int status_main(const std::vector<std::string>& args);
// facetrack record and replay (src/commands/record.cpp): MCAP files (mcap.h).
int record_main(const std::vector<std::string>& args);
int replay_main(const std::vector<std::string>& args);
int info_main(const std::vector<std::string>& args);
// facetrack bridge (src/commands/bridge.cpp): Foxglove's WebSocket protocol and the live page.
int bridge_main(const std::vector<std::string>& args);

}  // namespace facetrack::app

// The subcommands, one table: a new one is a file under commands/ and a row here.
#include "facetrack/app/cli.h"
#include "facetrack/app/tools.h"

namespace facetrack::app {

const std::vector<Command>& commands() {
  static const std::vector<Command> table{
      {"run", "run the components of CONFIG (all in this process, or --only one)", run_main},
      {"launch", "run each component of CONFIG in its own process", launch_main},
      {"config", "show CONFIG fully resolved, every key with its unit and rule", config_main},
      {"report", "draw a run folder's plots (PNG, with gnuplot)", report_main},
      {"emulate", "play a create2 base or a dynamixel servo on a pseudo-terminal", emulate_main},
      {"detect", "find faces in an image, image list or video", detect_main},
      {"topics", "list the topics on a domain, with their writers and readers", topics_main},
      {"echo", "print a topic's samples as YAML or JSON lines", echo_main},
      {"hz", "measure a topic's rate and the gaps between its samples", hz_main},
      {"status", "show each component's last ComponentStatus as a table", status_main},
      {"record", "record every topic of CONFIG's robot into an MCAP file", record_main},
      {"replay", "publish an MCAP file that record wrote", replay_main},
      {"info", "check an MCAP file and print what it holds, per channel", info_main},
      {"bridge", "serve CONFIG's robot to Foxglove (WebSocket) and the live page", bridge_main},
      {"keystore", "make the certificates, keys and signed permissions of a secure deployment", keystore_main},
  };
  return table;
}

}  // namespace facetrack::app

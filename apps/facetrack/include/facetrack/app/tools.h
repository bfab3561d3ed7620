// The topic tools: facetrack topics, echo, hz and status (src/commands/tools.cpp).
//
// Inputs:  a DDS domain (--domain), a Fast DDS profiles file (--profile), a robot (--robot), a
//          discovery timeout (--timeout, s).
// Outputs: text on stdout. Exit 0 done, 1 nothing found within the timeout, 2 bad input.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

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

int topics_main(const std::vector<std::string>& args);
int echo_main(const std::vector<std::string>& args);
int hz_main(const std::vector<std::string>& args);
int status_main(const std::vector<std::string>& args);
// facetrack record and replay (src/commands/record.cpp): MCAP files (mcap.h).
int record_main(const std::vector<std::string>& args);
int replay_main(const std::vector<std::string>& args);

}  // namespace facetrack::app

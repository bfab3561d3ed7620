#include "dds_support.h"

#include "test_support.h"

namespace facetrack::test {

config::ConfigNode yaml_config(const std::string& yaml) {
  return config::ConfigNode::load(write_file(fresh_dir("yaml"), "config.yaml", yaml), {});
}

runtime::RunContext test_context(int domain, runtime::ClockMode clock, std::uint32_t frames) {
  runtime::RunContext ctx;
  ctx.dds.domain = domain;
  ctx.dds.profile_file = config_path("fastdds_loopback.xml");
  ctx.dds.robot = "testbot";
  ctx.clock = clock;
  ctx.frames = frames;
  ctx.stall_timeout = 20.0;
  // Tests send commands one at a time: a deadline would report every pause. A test of the
  // deadline sets its own.
  ctx.dds.command_deadline = 30.0;
  return ctx;
}

}  // namespace facetrack::test

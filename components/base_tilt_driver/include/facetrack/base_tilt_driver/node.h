// The base_tilt_driver participant: the thin DDS adapter around DriverCore and a hardware backend.
//
// Inputs:  WheelCommand.   Outputs: RobotState.
// Lockstep: RobotState k+1 is published once the command for frame k has been applied for one
// camera period, which is what lets the camera take frame k+1. Real time: RobotState at `rate`,
// and a command older than command_timeout when it arrives is ignored, never applied. A device
// that goes away (or a base safety event) is a FAULT with zero speeds; the driver tries to
// reconnect every reconnect_period and, once back, moves again only on a command captured after
// the reconnection. A second live writer of WheelCommand for this robot (another process, a
// stranger) stops the robot likewise, DEGRADED and naming both, until only one remains.
#pragma once

#include <memory>

#include "facetrack/base_tilt_driver/driver.h"
#include "facetrack/runtime/component.h"

namespace facetrack::base_tilt_driver {

class BaseTiltDriverNode : public runtime::Component {
 public:
  BaseTiltDriverNode(const runtime::RunContext& ctx, const DriverConfig& config);

 private:
  void run() override;
  void on_exit() override;
  void run_lockstep();
  void run_realtime();
  void publish_state(std::uint32_t seq, std::int64_t stamp_ns, const HardwareState& hw);
  // Counts and reports what the core did with a command: a refusal is a dropped sample with its
  // reason in last_error and a throttled warning; accel shaping is only counted.
  void account(const msg::WheelCommand& cmd, CommandOutcome outcome);
  // Real time: true while more than one live participant writes WheelCommand for this robot;
  // the robot is then stopped and the component DEGRADED, naming them.
  bool check_writers(std::chrono::steady_clock::time_point now);
  // Real time: applies `cmd` when it is fresh and its writer alone; true when it was applied (the
  // watchdog restarts). A stale one, or one beside a second writer, is counted and refused.
  bool take_command(std::chrono::steady_clock::time_point now, const msg::WheelCommand& cmd,
                    std::int64_t& reconnected_ns);

  DriverConfig config_;
  std::unique_ptr<BaseBackend> base_;
  std::unique_ptr<TiltBackend> tilt_;
  DriverCore core_;
  runtime::Input<msg::WheelCommand>& commands_;
  runtime::Output<msg::RobotState>& states_;
  runtime::Throttle stale_throttle_;
  runtime::Throttle resend_throttle_;
  runtime::Throttle reconnect_throttle_;
  runtime::Throttle reject_throttle_;
  std::uint64_t limited_ = 0;  // commands shaped by the accel limits
  std::uint32_t last_command_seq_ = 0;
  std::int64_t now_ns_ = 0;
  bool second_writer_ = false;
  CommandOutcome last_refusal_ = CommandOutcome::Applied;
  std::uint64_t writers_seen_ = ~0ull;  // the matched-writers generation last examined
  std::chrono::steady_clock::time_point last_writer_check_{};
};

}  // namespace facetrack::base_tilt_driver

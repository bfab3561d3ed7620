// The Create 2 and Dynamixel emulators on pseudo-terminals under a test folder, and the --set
// overrides that point a deployment's driver at them.
#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "facetrack/emulators/create2_emulator.h"
#include "facetrack/emulators/dynamixel_emulator.h"

namespace facetrack::test {

struct EmulatedDevices {
  explicit EmulatedDevices(const std::string& dir) : base(dir + "/create2"), tilt(1, dir + "/dynamixel") {}
  emulators::Create2Emulator base;
  emulators::DynamixelEmulator tilt;

  std::vector<std::string> overrides() const {
    return {"--set", "components.base_tilt_driver.create2.port=" + base.port(), "--set",
            "components.base_tilt_driver.dynamixel.port=" + tilt.port()};
  }
  // The first Drive Direct (a zero one if `zero_only`) received at or after `t`, waiting up to
  // 3 s for it; nothing if none came.
  std::optional<emulators::Create2Emulator::Drive> first_drive_after(std::chrono::steady_clock::time_point t,
                                                                     bool zero_only) const {
    for (const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(3);
         std::chrono::steady_clock::now() < until;) {
      for (const auto& d : base.drives())
        if (d.at >= t && (!zero_only || (d.right_mm_s == 0 && d.left_mm_s == 0))) return d;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));  // polling a record: no event to wait on
    }
    return std::nullopt;
  }
};

}  // namespace facetrack::test

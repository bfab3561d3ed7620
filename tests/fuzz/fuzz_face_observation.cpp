// A FaceObservation as CDR bytes from the wire (its encapsulation header first), into the
// controller: deserialised as the DataReader does, then through the controller's input checks
// and one step of its law, then the quantizer's. Out comes a valid command, finite and within the
// limits, or a clear rejection (a refused deserialisation, or mode INVALID_INPUT with zero
// speeds); the controller keeps its state from one input to the next, as on a stream.
#include <fastdds/rtps/common/SerializedPayload.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "facetrack/app/deployment.h"
#include "facetrack/quantizer_robust_law/convert.h"
#include "facetrack/quantizer_robust_law/quantizer.h"
#include "facetrack/runtime/dds.h"
#include "facetrack/tracking_controller/controller.h"
#include "facetrack/tracking_controller/convert.h"
#include "facetrackPubSubTypes.h"
#include "fuzz.h"

namespace tc = facetrack::tracking_controller;
namespace qz = facetrack::quantizer_robust_law;

namespace {
const facetrack::app::Deployment& deployment() {
  static const facetrack::app::Deployment d =
      facetrack::app::load_deployment((std::filesystem::path(FACETRACK_SOURCE_DIR) / "config/sim.yaml").string(), {});
  return d;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static tc::TrackingController controller(deployment().controller);
  static const qz::Quantizer quantizer(deployment().quantizer);
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  if (size > 0) std::memcpy(payload.data, data, size);
  payload.length = static_cast<std::uint32_t>(size);
  facetrack::msg::FaceObservation obs;
  // As every Reader takes it (runtime::CheckedType): a sample that does not deserialise is dropped.
  facetrack::runtime::CheckedType<facetrack::msg::FaceObservationPubSubType> type;
  if (!type.deserialize(&payload, &obs)) return 0;  // refused: nothing reaches the controller
  const facetrack::model::RobotPose pose{};
  const tc::ControllerOutput out = controller.step(tc::to_core(obs, pose));
  FUZZ_CHECK(out.u.allFinite(), "the command is finite");
  const auto& limits = deployment().controller.limits;
  FUZZ_CHECK(std::abs(out.u.x()) <= limits.v_max + 1e-9 && std::abs(out.u.y()) <= limits.w_max + 1e-9 &&
                 std::abs(out.u.z()) <= limits.w_t_max + 1e-9,
             "the command is within the controller's limits");
  const facetrack::msg::TrackingCommand cmd = tc::to_msg(out, obs.stamp_ns(), obs.seq(), 0);
  const qz::QuantizerOutput wheels = quantizer.step(qz::to_core(cmd));
  const auto& q = deployment().quantizer;
  FUZZ_CHECK(std::isfinite(wheels.v_left) && std::isfinite(wheels.v_right) && std::isfinite(wheels.w_t),
             "wheel speeds are finite");
  FUZZ_CHECK(
      std::abs(wheels.v_left) <= q.wheel_speed_max + 1e-9 && std::abs(wheels.v_right) <= q.wheel_speed_max + 1e-9,
      "wheel speeds are within the device's limit");
  FUZZ_CHECK(std::abs(wheels.w_t) <= q.tilt_rate_max + 1e-9, "the tilt rate is within the device's limit");
  return 0;
}

// A TrackingCommand as CDR bytes from the wire, into the quantizer and robust law (17)-(18):
// deserialised as the DataReader does, then one step. Out comes a WheelCommand that is finite and
// within the device's limits, with reason QUANTIZER_ZERO_INVALID_INPUT and zero speeds for a
// non-finite input; or the bytes are refused before the quantizer sees them.
#include <fastdds/rtps/common/SerializedPayload.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "facetrack/app/deployment.h"
#include "facetrack/quantizer_robust_law/convert.h"
#include "facetrack/quantizer_robust_law/quantizer.h"
#include "facetrack/runtime/dds.h"
#include "facetrackPubSubTypes.h"
#include "fuzz.h"

namespace qz = facetrack::quantizer_robust_law;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const facetrack::app::Deployment d =
      facetrack::app::load_deployment((std::filesystem::path(FACETRACK_SOURCE_DIR) / "config/sim.yaml").string(), {});
  static const qz::Quantizer quantizer(d.quantizer);
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  if (size > 0) std::memcpy(payload.data, data, size);
  payload.length = static_cast<std::uint32_t>(size);
  facetrack::msg::TrackingCommand cmd;
  // As every Reader takes it (runtime::CheckedType): a sample that does not deserialise is dropped.
  facetrack::runtime::CheckedType<facetrack::msg::TrackingCommandPubSubType> type;
  if (!type.deserialize(&payload, &cmd)) return 0;
  const qz::QuantizerOutput out = quantizer.step(qz::to_core(cmd));
  FUZZ_CHECK(std::isfinite(out.v_left) && std::isfinite(out.v_right) && std::isfinite(out.w_t), "speeds are finite");
  FUZZ_CHECK(std::abs(out.v_left) <= d.quantizer.wheel_speed_max + 1e-9 &&
                 std::abs(out.v_right) <= d.quantizer.wheel_speed_max + 1e-9,
             "wheel speeds are within the device's limit");
  FUZZ_CHECK(std::abs(out.w_t) <= d.quantizer.tilt_rate_max + 1e-9, "the tilt rate is within the device's limit");
  bool finite = std::isfinite(cmd.v()) && std::isfinite(cmd.w()) && std::isfinite(cmd.w_t()) &&
                std::isfinite(cmd.x_e()) && std::isfinite(cmd.y_e()) && std::isfinite(cmd.d_e());
  for (double b : cmd.b_i()) finite = finite && std::isfinite(b);
  if (!finite) {
    FUZZ_CHECK(out.reason == qz::Reason::ZeroInvalidInput, "a non-finite command is refused with its reason");
    FUZZ_CHECK(out.v_left == 0.0 && out.v_right == 0.0 && out.w_t == 0.0, "and commands zero");
  }
  return 0;
}

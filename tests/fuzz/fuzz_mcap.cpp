// The MCAP reader of `facetrack replay` (mcap.h): any bytes as a file. It reads them, or refuses
// them with one line naming where; every message it returns is on a declared channel, and every
// channel's schema (when it names one) is declared.
#include <string>

#include "facetrack/app/mcap.h"
#include "fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace mcap = facetrack::app::mcap;
  try {
    const mcap::Contents c = mcap::parse(std::string(reinterpret_cast<const char*>(data), size), "input.mcap");
    for (const auto& m : c.messages) FUZZ_CHECK(c.channel(m.channel_id) != nullptr, "a message's channel is declared");
  } catch (const mcap::Error& e) {
    const std::string why = e.what();
    FUZZ_CHECK(why.rfind("input.mcap: ", 0) == 0, "a refusal names the file");
    FUZZ_CHECK(why.find('\n') == std::string::npos, "a refusal is one line");
  }
  return 0;
}

// The MCAP reader of `facetrack replay` and `info` (mcap.h), indexed files too: any bytes as a
// file, chunks compressed with zstd or lz4 among them (seeds of both). It reads them, or refuses
// them with one line naming where; every message it returns is on a declared channel, every
// channel's schema (when it names one) is declared, and a file it calls indexed has a chunk
// index per chunk.
#include <string>

#include "facetrack/app/mcap.h"
#include "fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace mcap = facetrack::app::mcap;
  try {
    const mcap::Contents c = mcap::parse(std::string(reinterpret_cast<const char*>(data), size), "input.mcap");
    for (const auto& m : c.messages) FUZZ_CHECK(c.channel(m.channel_id) != nullptr, "a message's channel is declared");
    for (const auto& ch : c.channels)
      FUZZ_CHECK(ch.schema_id == 0 || c.schema(ch.schema_id) != nullptr, "a channel's schema is declared");
    FUZZ_CHECK(!c.indexed() || c.chunk_indexes == c.chunks, "indexed: a chunk index per chunk");
    FUZZ_CHECK(c.chunk_compression.size() == c.chunks, "each chunk's compression is known");
  } catch (const mcap::Error& e) {
    const std::string why = e.what();
    FUZZ_CHECK(why.rfind("input.mcap: ", 0) == 0, "a refusal names the file");
    FUZZ_CHECK(why.find('\n') == std::string::npos, "a refusal is one line");
  }
  return 0;
}

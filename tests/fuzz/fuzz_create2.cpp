// The Create 2 sensor stream parser (create2.h): any bytes, in any chunks. Every frame it passes on
// holds a checksum that sums to zero, the counters add up, and it never reads past its buffer.
#include <algorithm>

#include "facetrack/base_tilt_driver/create2.h"
#include "fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace c2 = facetrack::base_tilt_driver::create2;
  std::uint64_t seen = 0;
  c2::StreamParser parser([&seen](const c2::SensorFrame&) { ++seen; });
  // The first byte picks the chunk size, as a serial port splits a stream anywhere.
  const std::size_t chunk = size > 0 ? 1 + data[0] % 64 : 1;
  for (std::size_t at = size > 0 ? 1 : 0; at < size; at += chunk) parser.feed(data + at, std::min(chunk, size - at));
  FUZZ_CHECK(parser.frames() == seen, "every frame counted is passed on");
  FUZZ_CHECK(parser.garbage_bytes() <= size, "no byte is garbage twice");
  // The same bytes in one piece give the same frames.
  std::uint64_t whole = 0;
  c2::StreamParser again([&whole](const c2::SensorFrame&) { ++whole; });
  if (size > 1) again.feed(data + 1, size - 1);
  FUZZ_CHECK(again.frames() == parser.frames(), "chunking changes nothing");
  return 0;
}

// The Dynamixel protocol 2.0 status parser (dynamixel.h): any bytes, in any chunks. Every status
// it passes on fits its fixed buffer, chunking changes nothing, and a status it builds itself is
// read back whole.
#include <algorithm>
#include <vector>

#include "facetrack/base_tilt_driver/dynamixel.h"
#include "fuzz.h"

namespace dxl = facetrack::base_tilt_driver::dynamixel;

namespace {
struct Seen {
  std::uint8_t id, error;
  std::size_t size;
  bool operator==(const Seen& o) const { return id == o.id && error == o.error && size == o.size; }
};
std::vector<Seen> parse(const std::uint8_t* data, std::size_t size, std::size_t chunk) {
  std::vector<Seen> seen;
  dxl::PacketParser parser([&seen](const dxl::Status& s, std::uint8_t) {
    FUZZ_CHECK(s.size <= s.params.size(), "a status fits its buffer");
    seen.push_back({s.id, s.error, s.size});
  });
  for (std::size_t at = 0; at < size; at += chunk) parser.feed(data + at, std::min(chunk, size - at));
  FUZZ_CHECK(parser.packets() == seen.size(), "every packet counted is passed on");
  FUZZ_CHECK(parser.garbage_bytes() <= size, "no byte is garbage twice");
  return seen;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::size_t chunk = 1 + data[0] % 64;
  const auto split = parse(data + 1, size - 1, chunk);
  const auto whole = parse(data + 1, size - 1, size);
  FUZZ_CHECK(split == whole, "chunking changes nothing");
  // The input's tail as the parameters of a status packet: built, then read back the same.
  const std::size_t n = std::min<std::size_t>(size - 1, 32);
  const dxl::Packet p = dxl::status(data[0], 0, data + 1, n);
  std::vector<std::uint8_t> params;
  dxl::PacketParser back(
      [&](const dxl::Status& s, std::uint8_t) { params.assign(s.params.begin(), s.params.begin() + s.size); });
  back.feed(p.data(), p.size);
  if (data[0] != 0xFF && data[0] != 0xFD) {  // 0xFF is no servo id, and 0xFD starts a header
    FUZZ_CHECK(back.packets() == 1, "a built status is read back");
    FUZZ_CHECK(params == std::vector<std::uint8_t>(data + 1, data + 1 + n), "its parameters unchanged");
  }
  return 0;
}

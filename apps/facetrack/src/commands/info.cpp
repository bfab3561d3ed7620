// facetrack info FILE.mcap: what a recording holds, as `mcap info` prints it.
#include <algorithm>
#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>

#include "facetrack/app/cli.h"
#include "facetrack/app/mcap.h"
#include "facetrack/app/tools.h"

namespace facetrack::app {

namespace {

const char* kInfoUsage =
    "usage: facetrack info FILE\n"
    "\n"
    "Checks an MCAP file whole (framing, channels, the data section's CRC) and prints what it holds:\n"
    "its library, the message count, start, end and duration, its chunks and their compression,\n"
    "and per channel the topic, the messages and their rate, the schema and the encodings.\n"
    "A damaged, truncated or foreign file is one line and exit 2.\n"
    "\n"
    "options:\n"
    "  -h, --help          show this text\n";

struct PerChannel {
  std::uint64_t count = 0;
  std::uint64_t first = UINT64_MAX, last = 0;  // log times, ns
};

}  // namespace

int info_main(const std::vector<std::string>& args) {
  std::string path;
  if (!Options("info", kInfoUsage, args).positional("FILE", path).parse()) return 0;
  mcap::Contents c;
  try {
    c = mcap::read(path);
  } catch (const mcap::Error& e) {
    std::cerr << "facetrack: " << e.what() << "\n";
    return 2;
  }
  std::map<std::uint16_t, PerChannel> per;
  std::uint64_t first = UINT64_MAX, last = 0;
  for (const auto& m : c.messages) {
    auto& p = per[m.channel_id];
    ++p.count;
    p.first = std::min(p.first, m.log_time);
    p.last = std::max(p.last, m.log_time);
    first = std::min(first, m.log_time);
    last = std::max(last, m.log_time);
  }
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(path, ec);
  std::printf("file:        %s (%" PRIuMAX " bytes)\n", path.c_str(), static_cast<std::uintmax_t>(ec ? 0 : bytes));
  std::printf("library:     %s\n", c.library.empty() ? "-" : c.library.c_str());
  std::printf("profile:     %s\n", c.profile.empty() ? "-" : c.profile.c_str());
  std::printf("messages:    %zu\n", c.messages.size());
  if (c.messages.empty()) {
    std::printf("duration:    -\n");
  } else {
    std::printf("duration:    %.3f s\n", static_cast<double>(last - first) * 1e-9);
    std::printf("start:       %" PRIu64 " ns (log time)\n", first);
    std::printf("end:         %" PRIu64 " ns\n", last);
  }
  if (c.chunks == 0) {
    std::printf("compression: none (no chunks: not indexed)\n");
  } else {
    std::map<std::string, std::uint64_t> kinds;
    for (const auto& k : c.chunk_compression) ++kinds[k.empty() ? "none" : k];
    std::printf("compression:");
    for (const auto& [k, n] : kinds) std::printf(" %s [%" PRIu64 "/%" PRIu64 " chunks]", k.c_str(), n, c.chunks);
    std::printf(" (%" PRIu64 " bytes of records in %" PRIu64 ": %.1f%%)\n", c.uncompressed_bytes, c.compressed_bytes,
                c.uncompressed_bytes > 0
                    ? 100.0 * static_cast<double>(c.compressed_bytes) / static_cast<double>(c.uncompressed_bytes)
                    : 0.0);
  }
  std::printf("indexed:     %s\n", c.indexed()    ? "yes (statistics, a chunk index per chunk, message indexes)"
                                   : c.statistics ? "statistics only"
                                                  : "no (a reader must stream it whole)");
  std::printf("data crc:    %s\n", c.data_crc ? "present, matches" : "none");
  std::printf("channels:    %zu\n", c.channels.size());
  for (const auto& ch : c.channels) {
    const PerChannel p = per.count(ch.id) ? per[ch.id] : PerChannel{};
    const mcap::Schema* s = c.schema(ch.schema_id);
    std::printf("  (%u) %-45s %6" PRIu64 " msgs", static_cast<unsigned>(ch.id), ch.topic.c_str(), p.count);
    if (p.count > 1 && p.last > p.first)
      std::printf(" (%.2f Hz)", static_cast<double>(p.count - 1) / (static_cast<double>(p.last - p.first) * 1e-9));
    std::printf(" : %s [%s] %s\n", s != nullptr ? s->name.c_str() : "-", s != nullptr ? s->encoding.c_str() : "-",
                ch.message_encoding.c_str());
  }
  std::printf("schemas:     %zu\n", c.schemas.size());
  return 0;
}

}  // namespace facetrack::app

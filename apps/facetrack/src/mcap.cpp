#include "facetrack/app/mcap.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>

#include <lz4frame.h>
#include <zstd.h>

namespace facetrack::app::mcap {

namespace {

constexpr char kMagic[8] = {'\x89', 'M', 'C', 'A', 'P', '0', '\r', '\n'};
enum Op : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

// A chunk's records uncompressed, at most: a file that claims more is refused, not believed.
constexpr std::uint64_t kMaxChunk = 1ull << 30;

// CRC-32 (IEEE 802.3, reflected 0xEDB88320, as zlib's crc32): what MCAP's CRC fields hold.
const std::uint32_t* crc_table() {
  static const auto table = [] {
    static std::uint32_t t[256];
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  return table;
}

template <class T>
void put(std::string& out, T v) {
  for (std::size_t i = 0; i < sizeof(T); ++i)
    out += static_cast<char>((static_cast<std::uint64_t>(v) >> (8 * i)) & 0xff);
}
void put_string(std::string& out, const std::string& s) {
  put<std::uint32_t>(out, static_cast<std::uint32_t>(s.size()));
  out += s;
}
void put_record(std::string& out, std::uint8_t op, const std::string& body) {
  out += static_cast<char>(op);
  put<std::uint64_t>(out, body.size());
  out += body;
}

std::string compressed(const std::string& how, const std::string& in, const std::string& path) {
  std::string out;
  if (how == "zstd") {
    out.resize(ZSTD_compressBound(in.size()));
    const std::size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), 3);
    if (ZSTD_isError(n)) throw Error(path + ": zstd: " + ZSTD_getErrorName(n));
    out.resize(n);
  } else if (how == "lz4") {
    out.resize(LZ4F_compressFrameBound(in.size(), nullptr));
    const std::size_t n = LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), nullptr);
    if (LZ4F_isError(n)) throw Error(path + ": lz4: " + LZ4F_getErrorName(n));
    out.resize(n);
  } else {
    out = in;
  }
  return out;
}

// A chunk's records as they were before compression, exactly `size` bytes, or why not.
std::string decompressed(const std::string& how, const std::string& in, std::uint64_t size, std::string& why) {
  if (how == "") {
    if (in.size() != size) why = "its records are " + std::to_string(in.size()) + " bytes, not its uncompressed size";
    return in;
  }
  if (how != "zstd" && how != "lz4") {
    why = "compression '" + how.substr(0, 32) + "' is not one this reader knows (zstd, lz4 or none)";
    return {};
  }
  if (how == "zstd") {
    // A frame says its size (when its writer put it in): a chunk of one frame that claims
    // another is refused before anything is allocated for it.
    const unsigned long long framed = ZSTD_getFrameContentSize(in.data(), in.size());
    if (framed == ZSTD_CONTENTSIZE_ERROR) {
      why = "its zstd data is not a zstd frame";
      return {};
    }
    const std::size_t first = ZSTD_findFrameCompressedSize(in.data(), in.size());
    if (framed != ZSTD_CONTENTSIZE_UNKNOWN && !ZSTD_isError(first) && first == in.size() && framed != size) {
      why = "its zstd frame holds " + std::to_string(framed) + " bytes, not its uncompressed size";
      return {};
    }
  }
  std::string out(static_cast<std::size_t>(size), '\0');
  if (how == "zstd") {
    const std::size_t n = ZSTD_decompress(out.data(), out.size(), in.data(), in.size());
    if (ZSTD_isError(n))
      why = std::string("its zstd data does not decompress (") + ZSTD_getErrorName(n) + ")";
    else if (n != size)
      why = "its zstd data decompresses to " + std::to_string(n) + " bytes, not its uncompressed size";
    return out;
  }
  if (how == "lz4") {
    LZ4F_dctx* ctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) {
      why = "lz4: no decompression context";
      return out;
    }
    std::size_t at_in = 0, at_out = 0, hint = 1;
    while (hint != 0 && at_in < in.size()) {
      std::size_t src = in.size() - at_in, dst = out.size() - at_out;
      hint = LZ4F_decompress(ctx, out.data() + at_out, &dst, in.data() + at_in, &src, nullptr);
      if (LZ4F_isError(hint)) {
        why = std::string("its lz4 data does not decompress (") + LZ4F_getErrorName(hint) + ")";
        break;
      }
      at_in += src;
      at_out += dst;
      if (src == 0 && dst == 0) break;
    }
    LZ4F_freeDecompressionContext(ctx);
    if (why.empty() && (hint != 0 || at_out != size))
      why = "its lz4 data decompresses to " + std::to_string(at_out) + " bytes, not its uncompressed size";
  }
  return out;
}

// A record's body, read field by field; each read checks the body has the bytes.
class Body {
 public:
  Body(const std::string& data, std::size_t at, std::size_t size, std::string where)
      : data_(data), at_(at), end_(at + size), where_(std::move(where)) {}
  template <class T>
  T get(const char* field) {
    need(sizeof(T), field);
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i)
      v |= static_cast<std::uint64_t>(static_cast<unsigned char>(data_[at_ + i])) << (8 * i);
    at_ += sizeof(T);
    return static_cast<T>(v);
  }
  std::string bytes(std::size_t n, const char* field) {
    need(n, field);
    std::string s = data_.substr(at_, n);
    at_ += n;
    return s;
  }
  std::string string(const char* field) { return bytes(get<std::uint32_t>(field), field); }
  std::string rest() { return bytes(end_ - at_, "data"); }
  [[noreturn]] void fail(const std::string& why) const { throw Error(where_ + why); }

 private:
  void need(std::size_t n, const char* field) const {
    if (n > end_ - at_) fail(std::string(field) + " runs past the end of its record");
  }
  const std::string& data_;
  std::size_t at_, end_;
  std::string where_;
};

}  // namespace

std::uint32_t crc32_update(std::uint32_t crc, const char* data, std::size_t size) {
  const std::uint32_t* t = crc_table();
  crc = ~crc;
  for (std::size_t i = 0; i < size; ++i) crc = t[(crc ^ static_cast<unsigned char>(data[i])) & 0xff] ^ (crc >> 8);
  return ~crc;
}

bool known_compression(const std::string& name) { return name == "zstd" || name == "lz4" || name.empty(); }

Writer::Writer(const std::string& path, const std::string& library, WriterOptions options)
    : path_(path), options_(std::move(options)) {
  if (!known_compression(options_.compression))
    throw Error(path + ": compression '" + options_.compression + "': zstd, lz4 or none");
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) throw Error(path + ": cannot open for writing: " + std::strerror(errno));
  if (std::fwrite(kMagic, 1, sizeof kMagic, file_) != sizeof kMagic)
    throw Error(path + ": cannot write: " + std::strerror(errno));
  crc_ = crc32_update(0, kMagic, sizeof kMagic);
  position_ = sizeof kMagic;
  std::string body;
  put_string(body, "");  // profile: none of the well-known ones (ros1, ros2)
  put_string(body, library);
  record(kHeader, body);
  scratch_.reserve(1024);
}

Writer::~Writer() {
  try {
    finish();
  } catch (...) {
  }
}

void Writer::record(std::uint8_t op, const std::string& body) {
  if (file_ == nullptr) throw Error(path_ + ": already finished");
  std::string head;
  head += static_cast<char>(op);
  put<std::uint64_t>(head, body.size());
  if (std::fwrite(head.data(), 1, head.size(), file_) != head.size() ||
      std::fwrite(body.data(), 1, body.size(), file_) != body.size())
    throw Error(path_ + ": cannot write: " + std::strerror(errno));
  crc_ = crc32_update(crc32_update(crc_, head.data(), head.size()), body.data(), body.size());
  position_ += head.size() + body.size();
}

void Writer::flush() {
  if (file_ == nullptr) throw Error(path_ + ": already finished");
  close_chunk();
  if (std::fflush(file_) != 0) throw Error(path_ + ": cannot write: " + std::strerror(errno));
}

// The open chunk, compressed, then a MessageIndex per channel in it; its ChunkIndex kept for the
// summary.
void Writer::close_chunk() {
  if (chunk_.empty()) return;
  const std::string records = compressed(options_.compression, chunk_, path_);
  std::string body;
  put<std::uint64_t>(body, chunk_start_);
  put<std::uint64_t>(body, chunk_end_);
  put<std::uint64_t>(body, chunk_.size());
  put<std::uint32_t>(body, crc32_update(0, chunk_.data(), chunk_.size()));
  put_string(body, options_.compression);
  put<std::uint64_t>(body, records.size());
  body += records;
  const std::uint64_t chunk_at = position_;
  record(kChunk, body);
  const std::uint64_t chunk_length = position_ - chunk_at, indexes_at = position_;
  std::string offsets;
  for (const auto& [channel, entries] : chunk_index_) {
    put<std::uint16_t>(offsets, channel);
    put<std::uint64_t>(offsets, position_);
    std::string index;
    put<std::uint16_t>(index, channel);
    put_string(index, entries);  // an array: its byte length, then (log time, offset) pairs
    record(kMessageIndex, index);
  }
  std::string ci;
  put<std::uint64_t>(ci, chunk_start_);
  put<std::uint64_t>(ci, chunk_end_);
  put<std::uint64_t>(ci, chunk_at);
  put<std::uint64_t>(ci, chunk_length);
  put_string(ci, offsets);
  put<std::uint64_t>(ci, position_ - indexes_at);
  put_string(ci, options_.compression);
  put<std::uint64_t>(ci, records.size());
  put<std::uint64_t>(ci, chunk_.size());
  put_record(chunk_indexes_, kChunkIndex, ci);
  ++chunk_count_;
  chunk_.clear();
  chunk_index_.clear();
}

void Writer::schema(const Schema& s) {
  std::string body;
  put<std::uint16_t>(body, s.id);
  put_string(body, s.name);
  put_string(body, s.encoding);
  put_string(body, s.data);  // uint32 length prefix, as the spec's bytes fields have
  record(kSchema, body);
  put_record(schemas_, kSchema, body);
  ++schema_count_;
}

void Writer::channel(const Channel& c) {
  std::string body;
  put<std::uint16_t>(body, c.id);
  put<std::uint16_t>(body, c.schema_id);
  put_string(body, c.topic);
  put_string(body, c.message_encoding);
  std::string map;
  for (const auto& [k, v] : c.metadata) put_string(map, k), put_string(map, v);
  put_string(body, map);  // a map is its byte length, then its entries
  record(kChannel, body);
  put_record(channels_, kChannel, body);
  ++channel_count_;
}

void Writer::message(const Message& m) {
  scratch_.clear();
  put<std::uint16_t>(scratch_, m.channel_id);
  put<std::uint32_t>(scratch_, m.sequence);
  put<std::uint64_t>(scratch_, m.log_time);
  put<std::uint64_t>(scratch_, m.publish_time);
  scratch_ += m.data;
  if (messages_ == 0 || m.log_time < start_time_) start_time_ = m.log_time;
  end_time_ = std::max(end_time_, m.log_time);
  ++messages_;
  ++per_channel_[m.channel_id];
  if (!options_.chunked) {
    record(kMessage, scratch_);
    return;
  }
  if (file_ == nullptr) throw Error(path_ + ": already finished");
  if (chunk_.empty()) chunk_start_ = chunk_end_ = m.log_time;
  chunk_start_ = std::min(chunk_start_, m.log_time);
  chunk_end_ = std::max(chunk_end_, m.log_time);
  std::string& index = chunk_index_[m.channel_id];
  put<std::uint64_t>(index, m.log_time);
  put<std::uint64_t>(index, chunk_.size());
  put_record(chunk_, kMessage, scratch_);
  if (chunk_.size() >= options_.chunk_size) close_chunk();
}

void Writer::finish() {
  if (file_ == nullptr) return;
  close_chunk();
  std::string end;
  put<std::uint32_t>(end, crc_);  // data_section_crc: every byte before this record, magic included
  record(kDataEnd, end);
  std::string tail;  // the summary, its offsets and the footer, written at once
  std::uint64_t summary_start = 0, offsets_start = 0;
  if (options_.chunked) {
    summary_start = position_;
    std::string stats;
    put<std::uint64_t>(stats, messages_);
    put<std::uint16_t>(stats, schema_count_);
    put<std::uint32_t>(stats, channel_count_);
    put<std::uint32_t>(stats, 0);  // attachments
    put<std::uint32_t>(stats, 0);  // metadata
    put<std::uint32_t>(stats, chunk_count_);
    put<std::uint64_t>(stats, start_time_);
    put<std::uint64_t>(stats, end_time_);
    std::string counts;
    for (const auto& [channel, n] : per_channel_) put<std::uint16_t>(counts, channel), put<std::uint64_t>(counts, n);
    put_string(stats, counts);
    std::string statistics;
    put_record(statistics, kStatistics, stats);
    std::string offsets;
    for (const auto& [op, group] : {std::pair<std::uint8_t, const std::string*>{kSchema, &schemas_},
                                    {kChannel, &channels_},
                                    {kStatistics, &statistics},
                                    {kChunkIndex, &chunk_indexes_}}) {
      if (group->empty()) continue;
      std::string so;
      put<std::uint8_t>(so, op);
      put<std::uint64_t>(so, summary_start + tail.size());
      put<std::uint64_t>(so, group->size());
      put_record(offsets, kSummaryOffset, so);
      tail += *group;
    }
    offsets_start = summary_start + tail.size();
    tail += offsets;
  }
  tail += static_cast<char>(kFooter);
  put<std::uint64_t>(tail, 20);
  put<std::uint64_t>(tail, summary_start);  // 0: no summary section
  put<std::uint64_t>(tail, offsets_start);  // 0: no summary offsets
  // summary_crc: from the summary's start through the field before it (0: none).
  put<std::uint32_t>(tail, options_.chunked ? crc32_update(0, tail.data(), tail.size()) : 0);
  const bool wrote = std::fwrite(tail.data(), 1, tail.size(), file_) == tail.size();
  const bool ok = wrote && std::fwrite(kMagic, 1, sizeof kMagic, file_) == sizeof kMagic;
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!ok || !closed) throw Error(path_ + ": cannot finish writing: " + std::strerror(errno));
}

const Channel* Contents::channel(std::uint16_t id) const {
  for (const auto& c : channels)
    if (c.id == id) return &c;
  return nullptr;
}

const Schema* Contents::schema(std::uint16_t id) const {
  for (const auto& s : schemas)
    if (s.id == id) return &s;
  return nullptr;
}

Contents read(const std::string& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (std::filesystem::is_directory(status)) throw Error(path + ": is a folder, not an MCAP file");
  if (std::filesystem::exists(status) && !std::filesystem::is_regular_file(status))
    throw Error(path + ": not a regular file (a device, a pipe or a socket), not an MCAP file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open");
  return parse(std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>()), path);
}

namespace {

// Reads one file's records into a Contents, checking each as it goes.
class Parser {
 public:
  Parser(const std::string& data, const std::string& path) : data_(data), path_(path) {}

  Contents run() {
    if (data_.size() < sizeof kMagic || std::memcmp(data_.data(), kMagic, sizeof kMagic) != 0)
      throw Error(path_ + ": not an MCAP file (it does not start with the MCAP magic bytes)");
    std::size_t at = sizeof kMagic;
    bool footer = false;
    for (std::size_t n = 1; !footer; ++n) {
      const std::string where = path_ + ": record " + std::to_string(n) + " at byte " + std::to_string(at) + ": ";
      if (at == data_.size()) throw Error(where + "the file ends before its footer (truncated)");
      const auto [op, length] = frame(data_, at, where, "the file");
      Body b(data_, at + 9, static_cast<std::size_t>(length), where);
      if (n == 1 && op != kHeader) b.fail("the first record must be the header");
      if (summary_ && summary_start_ == 0) summary_start_ = at;
      switch (op) {
        case kHeader:
          if (n != 1) b.fail("a second header");
          c_.profile = b.string("profile");
          c_.library = b.string("library");
          break;
        case kChunk:
          if (summary_) b.fail("a chunk after the data section's end");
          chunk(b, at, where);
          break;
        case kSchema:
        case kChannel:
        case kMessage:
          declared(op, b);
          break;
        case kMessageIndex:
          if (summary_) b.fail("a message index after the data section's end");
          b.get<std::uint16_t>("channel id");
          b.string("records");
          ++c_.message_indexes;
          break;
        case kChunkIndex: {
          if (!summary_) b.fail("a chunk index in the data section");
          b.get<std::uint64_t>("message start time");
          b.get<std::uint64_t>("message end time");
          const auto chunk_at = b.get<std::uint64_t>("chunk start offset");
          if (chunk_starts_.count(chunk_at) == 0)
            b.fail("a chunk index points at byte " + std::to_string(chunk_at) + ", where no chunk starts");
          ++c_.chunk_indexes;
          break;
        }
        case kStatistics: {
          if (!summary_) b.fail("statistics in the data section");
          const auto messages = b.get<std::uint64_t>("message count");
          b.get<std::uint16_t>("schema count");
          b.get<std::uint32_t>("channel count");
          b.get<std::uint32_t>("attachment count");
          b.get<std::uint32_t>("metadata count");
          const auto chunks = b.get<std::uint32_t>("chunk count");
          b.get<std::uint64_t>("message start time");
          b.get<std::uint64_t>("message end time");
          stats_messages_ = messages;
          stats_chunks_ = chunks;
          const std::string map = b.string("channel message counts");
          Body m(map, 0, map.size(), where + "channel message counts: ");
          for (std::size_t used = 0; used < map.size(); used += 10) {
            const auto channel = m.get<std::uint16_t>("channel id");
            stats_per_channel_[channel] = m.get<std::uint64_t>("count");
          }
          c_.statistics = true;
          statistics_where_ = where;
          break;
        }
        case kDataEnd: {
          if (summary_) b.fail("a second data end");
          // The CRC of every byte before this record; 0: not computed (a writer may leave it out).
          const auto crc = b.get<std::uint32_t>("data section crc");
          const std::uint32_t actual = crc == 0 ? 0 : crc32_update(0, data_.data(), at);
          if (crc != 0 && crc != actual)
            b.fail("the data section's CRC does not match (recorded " + std::to_string(crc) + ", computed " +
                   std::to_string(actual) + "): the file was damaged after it was written");
          c_.data_crc = crc != 0;
          summary_ = true;
          break;
        }
        case kFooter: {
          footer = true;
          const auto start = b.get<std::uint64_t>("summary start");
          b.get<std::uint64_t>("summary offset start");
          const auto crc = b.get<std::uint32_t>("summary crc");
          const std::uint64_t first = summary_start_ == at ? 0 : summary_start_;  // no record between
          if (start != 0 && start != first)
            b.fail("the footer's summary start (" + std::to_string(start) + ") is not where the summary begins (" +
                   std::to_string(first) + ")");
          if (start != 0 && crc != 0) {
            const std::uint32_t actual = crc32_update(0, data_.data() + start, at + 9 + 16 - start);
            if (crc != actual)
              b.fail("the summary's CRC does not match (recorded " + std::to_string(crc) + ", computed " +
                     std::to_string(actual) + "): the file was damaged after it was written");
          }
          break;
        }
        default:
          break;  // records this reader does not use (attachments, metadata, summary offsets)
      }
      at += 9 + static_cast<std::size_t>(length);
    }
    if (data_.size() - at != sizeof kMagic || std::memcmp(data_.data() + at, kMagic, sizeof kMagic) != 0)
      throw Error(path_ + ": byte " + std::to_string(at) + ": the footer is not followed by the closing magic bytes");
    if (c_.statistics) {
      // The summary must tell the truth about the data: a seeking reader believes it.
      std::map<std::uint16_t, std::uint64_t> counted;
      for (const auto& m : c_.messages) ++counted[m.channel_id];
      for (auto it = stats_per_channel_.begin(); it != stats_per_channel_.end();)
        it = it->second == 0 ? stats_per_channel_.erase(it) : std::next(it);
      if (stats_messages_ != c_.messages.size() || stats_chunks_ != c_.chunks || stats_per_channel_ != counted)
        throw Error(statistics_where_ + "the statistics count " + std::to_string(stats_messages_) + " messages in " +
                    std::to_string(stats_chunks_) + " chunks, the file holds " + std::to_string(c_.messages.size()) +
                    " in " + std::to_string(c_.chunks) + " (or per channel they differ)");
    }
    return std::move(c_);
  }

 private:
  // A record's opcode and length at `at` of `in`, checked to fit.
  static std::pair<std::uint8_t, std::uint64_t> frame(const std::string& in, std::size_t at, const std::string& where,
                                                      const char* what) {
    if (in.size() - at < 9) throw Error(where + std::string(what) + " ends inside the record's header (truncated)");
    Body head(in, at, 9, where);
    const auto op = head.get<std::uint8_t>("opcode");
    const auto length = head.get<std::uint64_t>("length");
    if (length > in.size() - at - 9)
      throw Error(where + "its length (" + std::to_string(length) + " bytes) runs past the end of " + what +
                  " (truncated)");
    return {op, length};
  }

  void chunk(Body& b, std::size_t at, const std::string& where) {
    b.get<std::uint64_t>("message start time");
    b.get<std::uint64_t>("message end time");
    const auto size = b.get<std::uint64_t>("uncompressed size");
    const auto crc = b.get<std::uint32_t>("uncompressed crc");
    const std::string how = b.string("compression");
    const auto length = b.get<std::uint64_t>("records length");
    if (length > kMaxChunk || size > kMaxChunk)
      b.fail("a chunk of more than " + std::to_string(kMaxChunk) + " bytes: refused");
    // A file may not unpack to more than 50 times its size (and 64 MB): a zstd bomb is refused, not read.
    const std::uint64_t cap = (64ull << 20) + 50ull * data_.size();
    if (c_.uncompressed_bytes + size > cap)
      b.fail("its chunks hold more than " + std::to_string(cap) +
             " bytes uncompressed (50 times the file and 64 MB): "
             "refused");
    const std::string stored = b.bytes(static_cast<std::size_t>(length), "records");
    std::string why;
    const std::string records = decompressed(how, stored, size, why);
    if (!why.empty()) b.fail("a chunk: " + why);
    if (crc != 0 && crc32_update(0, records.data(), records.size()) != crc)
      b.fail("a chunk's CRC does not match its records: the file was damaged after it was written");
    c_.chunk_compression.push_back(how);
    c_.compressed_bytes += stored.size();
    c_.uncompressed_bytes += records.size();
    ++c_.chunks;
    chunk_starts_.insert(at);
    for (std::size_t in = 0, k = 1; in < records.size(); ++k) {
      const std::string inner = where + "chunk record " + std::to_string(k) + " at byte " + std::to_string(in) + ": ";
      const auto [op, len] = frame(records, in, inner, "its chunk");
      Body r(records, in + 9, static_cast<std::size_t>(len), inner);
      if (op != kSchema && op != kChannel && op != kMessage)
        r.fail("opcode " + std::to_string(op) + " inside a chunk (only schemas, channels and messages belong there)");
      declared(op, r);
      in += 9 + static_cast<std::size_t>(len);
    }
  }

  // A schema, channel or message: in the data section or a chunk, or the summary's copy.
  void declared(std::uint8_t op, Body& b) {
    if (op == kSchema) {
      Schema s;
      s.id = b.get<std::uint16_t>("schema id");
      s.name = b.string("schema name");
      s.encoding = b.string("schema encoding");
      s.data = b.string("schema data");
      if (s.id == 0) b.fail("schema id 0 is reserved");
      if (schema_at_[s.id] >= 0) {
        const Schema* known = &c_.schemas[static_cast<std::size_t>(schema_at_[s.id])];
        if (known->name != s.name || known->encoding != s.encoding || known->data != s.data)
          b.fail("schema " + std::to_string(s.id) + " is declared twice, differently");
        return;
      }
      schema_at_[s.id] = static_cast<std::int32_t>(c_.schemas.size());
      c_.schemas.push_back(std::move(s));
    } else if (op == kChannel) {
      Channel ch;
      ch.id = b.get<std::uint16_t>("channel id");
      ch.schema_id = b.get<std::uint16_t>("schema id");
      ch.topic = b.string("topic");
      ch.message_encoding = b.string("message encoding");
      const std::string map = b.string("metadata");
      Body m(map, 0, map.size(), "");
      try {
        for (std::size_t used = 0; used < map.size();) {
          const std::string k = m.string("key"), v = m.string("value");
          ch.metadata[k] = v;
          used += 8 + k.size() + v.size();
        }
      } catch (const Error& e) {
        b.fail(std::string("metadata: ") + e.what());
      }
      if (ch.schema_id != 0 && schema_at_[ch.schema_id] < 0)
        b.fail("channel " + std::to_string(ch.id) + " names schema " + std::to_string(ch.schema_id) +
               ", which no earlier record declares");
      if (channel_at_[ch.id] >= 0) {
        const Channel* known = &c_.channels[static_cast<std::size_t>(channel_at_[ch.id])];
        if (known->schema_id != ch.schema_id || known->topic != ch.topic ||
            known->message_encoding != ch.message_encoding || known->metadata != ch.metadata)
          b.fail("channel " + std::to_string(ch.id) + " is declared twice, differently");
        return;
      }
      channel_at_[ch.id] = static_cast<std::int32_t>(c_.channels.size());
      c_.channels.push_back(std::move(ch));
    } else {
      if (summary_) b.fail("a message after the data section's end");
      Message msg;
      msg.channel_id = b.get<std::uint16_t>("channel id");
      msg.sequence = b.get<std::uint32_t>("sequence");
      msg.log_time = b.get<std::uint64_t>("log time");
      msg.publish_time = b.get<std::uint64_t>("publish time");
      msg.data = b.rest();
      if (channel_at_[msg.channel_id] < 0)  // not c_.channel(): a search per message
        b.fail("a message on channel " + std::to_string(msg.channel_id) + ", which no earlier record declares");
      c_.messages.push_back(std::move(msg));
    }
  }

  const std::string& data_;
  const std::string& path_;
  Contents c_;
  // Where each id's schema and channel are in c_ (-1: not declared): no search per record.
  std::vector<std::int32_t> schema_at_ = std::vector<std::int32_t>(65536, -1);
  std::vector<std::int32_t> channel_at_ = std::vector<std::int32_t>(65536, -1);
  bool summary_ = false;             // past DataEnd
  std::uint64_t summary_start_ = 0;  // the first record after DataEnd
  std::set<std::uint64_t> chunk_starts_;
  std::uint64_t stats_messages_ = 0, stats_chunks_ = 0;
  std::map<std::uint16_t, std::uint64_t> stats_per_channel_;
  std::string statistics_where_;
};

}  // namespace

Contents parse(const std::string& data, const std::string& path) { return Parser(data, path).run(); }

}  // namespace facetrack::app::mcap

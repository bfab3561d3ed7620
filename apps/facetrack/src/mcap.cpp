#include "facetrack/app/mcap.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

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
  kDataEnd = 0x0F,
};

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

Writer::Writer(const std::string& path, const std::string& library) : path_(path) {
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) throw Error(path + ": cannot open for writing: " + std::strerror(errno));
  if (std::fwrite(kMagic, 1, sizeof kMagic, file_) != sizeof kMagic)
    throw Error(path + ": cannot write: " + std::strerror(errno));
  crc_ = crc32_update(0, kMagic, sizeof kMagic);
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
}

void Writer::flush() {
  if (file_ == nullptr) throw Error(path_ + ": already finished");
  if (std::fflush(file_) != 0) throw Error(path_ + ": cannot write: " + std::strerror(errno));
}

void Writer::schema(const Schema& s) {
  std::string body;
  put<std::uint16_t>(body, s.id);
  put_string(body, s.name);
  put_string(body, s.encoding);
  put_string(body, s.data);  // uint32 length prefix, as the spec's bytes fields have
  record(kSchema, body);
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
}

void Writer::message(const Message& m) {
  scratch_.clear();
  put<std::uint16_t>(scratch_, m.channel_id);
  put<std::uint32_t>(scratch_, m.sequence);
  put<std::uint64_t>(scratch_, m.log_time);
  put<std::uint64_t>(scratch_, m.publish_time);
  scratch_ += m.data;
  record(kMessage, scratch_);
}

void Writer::finish() {
  if (file_ == nullptr) return;
  std::string end;
  put<std::uint32_t>(end, crc_);  // data_section_crc: every byte before this record, magic included
  record(kDataEnd, end);
  std::string footer;
  put<std::uint64_t>(footer, 0);  // summary_start: no summary section
  put<std::uint64_t>(footer, 0);  // summary_offset_start
  put<std::uint32_t>(footer, 0);  // summary_crc
  record(kFooter, footer);
  const bool ok = std::fwrite(kMagic, 1, sizeof kMagic, file_) == sizeof kMagic;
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

Contents parse(const std::string& data, const std::string& path) {
  if (data.size() < sizeof kMagic || std::memcmp(data.data(), kMagic, sizeof kMagic) != 0)
    throw Error(path + ": not an MCAP file (it does not start with the MCAP magic bytes)");
  Contents c;
  std::size_t at = sizeof kMagic;
  bool footer = false;
  for (std::size_t n = 1; !footer; ++n) {
    const std::string where = path + ": record " + std::to_string(n) + " at byte " + std::to_string(at) + ": ";
    if (at == data.size()) throw Error(where + "the file ends before its footer (truncated)");
    if (data.size() - at < 9) throw Error(where + "the file ends inside the record's header (truncated)");
    Body head(data, at, 9, where);
    const auto op = head.get<std::uint8_t>("opcode");
    const auto length = head.get<std::uint64_t>("length");
    if (length > data.size() - at - 9)
      throw Error(where + "its length (" + std::to_string(length) +
                  " bytes) runs past the end of the file (truncated)");
    Body b(data, at + 9, static_cast<std::size_t>(length), where);
    if (n == 1 && op != kHeader) b.fail("the first record must be the header");
    switch (op) {
      case kHeader:
        if (n != 1) b.fail("a second header");
        c.profile = b.string("profile");
        c.library = b.string("library");
        break;
      case kChunk: {
        b.get<std::uint64_t>("message start time");
        b.get<std::uint64_t>("message end time");
        b.get<std::uint64_t>("uncompressed size");
        b.get<std::uint32_t>("uncompressed crc");
        c.chunk_compression.push_back(b.string("compression"));
        ++c.chunks;
        break;
      }
      case kSchema: {
        Schema s;
        s.id = b.get<std::uint16_t>("schema id");
        s.name = b.string("schema name");
        s.encoding = b.string("schema encoding");
        s.data = b.string("schema data");
        if (s.id == 0) b.fail("schema id 0 is reserved");
        c.schemas.push_back(std::move(s));
        break;
      }
      case kChannel: {
        Channel ch;
        ch.id = b.get<std::uint16_t>("channel id");
        ch.schema_id = b.get<std::uint16_t>("schema id");
        ch.topic = b.string("topic");
        ch.message_encoding = b.string("message encoding");
        const std::string map = b.string("metadata");
        Body m(map, 0, map.size(), where + "metadata: ");
        for (std::size_t used = 0; used < map.size();) {
          const std::string k = m.string("key"), v = m.string("value");
          ch.metadata[k] = v;
          used += 8 + k.size() + v.size();
        }
        if (ch.schema_id != 0 && c.schema(ch.schema_id) == nullptr)
          b.fail("channel " + std::to_string(ch.id) + " names schema " + std::to_string(ch.schema_id) +
                 ", which no earlier record declares");
        c.channels.push_back(std::move(ch));
        break;
      }
      case kMessage: {
        Message msg;
        msg.channel_id = b.get<std::uint16_t>("channel id");
        msg.sequence = b.get<std::uint32_t>("sequence");
        msg.log_time = b.get<std::uint64_t>("log time");
        msg.publish_time = b.get<std::uint64_t>("publish time");
        msg.data = b.rest();
        if (c.channel(msg.channel_id) == nullptr)
          b.fail("a message on channel " + std::to_string(msg.channel_id) + ", which no earlier record declares");
        c.messages.push_back(std::move(msg));
        break;
      }
      case kDataEnd: {
        // The CRC of every byte before this record; 0: not computed (a writer may leave it out).
        const auto crc = b.get<std::uint32_t>("data section crc");
        const std::uint32_t actual = crc32_update(0, data.data(), at);
        if (crc != 0 && crc != actual)
          b.fail("the data section's CRC does not match (recorded " + std::to_string(crc) + ", computed " +
                 std::to_string(actual) + "): the file was damaged after it was written");
        c.data_crc = crc != 0;
        break;
      }
      case kFooter:
        footer = true;
        break;
      default:
        break;  // records this reader does not use (attachments, metadata, indexes)
    }
    at += 9 + static_cast<std::size_t>(length);
  }
  if (data.size() - at != sizeof kMagic || std::memcmp(data.data() + at, kMagic, sizeof kMagic) != 0)
    throw Error(path + ": byte " + std::to_string(at) + ": the footer is not followed by the closing magic bytes");
  return c;
}

}  // namespace facetrack::app::mcap

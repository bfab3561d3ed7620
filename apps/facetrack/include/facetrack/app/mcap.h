// MCAP files (https://mcap.dev/spec, format version 0): what `facetrack record` writes and
// `facetrack replay` reads. DDS-free.
//
// Inputs:  schemas (name, encoding, text), channels (topic, message encoding, schema) and
//          messages (channel, sequence, log and publish time in ns, payload bytes).
// Outputs: <Magic><Header><Schema|Channel|Message ...><DataEnd><Footer><Magic>, unchunked, with no
//          summary section (readers stream it); all integers little-endian. DataEnd holds the
//          CRC-32 of every byte before it, so a flipped bit anywhere in the data is caught.
// Reading checks every record's framing and refuses, at the first bad byte, with where it is:
// a file that is not MCAP, a truncated file, a record that overruns the file or its own length,
// a message on a channel never declared, a data section whose CRC does not match (0: none given).
#pragma once

#include <cstdint>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace facetrack::app::mcap {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Schema {
  std::uint16_t id = 0;  // 1..: 0 means "no schema"
  std::string name;      // "facetrack::msg::WheelCommand"
  std::string encoding;  // "omgidl"
  std::string data;      // the IDL text
};

struct Channel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;
  std::string topic;             // "facetrack/sim_robot/wheel_command"
  std::string message_encoding;  // "cdr"
  std::map<std::string, std::string> metadata;
};

struct Message {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0;      // ns since the Unix epoch: when the recorder received it
  std::uint64_t publish_time = 0;  // ns: when the writer wrote it (its source timestamp)
  std::string data;                // the payload as on the wire (CDR, with its encapsulation header)
};

class Writer {
 public:
  // Creates (or truncates) `path` and writes the magic and the header. Throws Error.
  Writer(const std::string& path, const std::string& library);
  ~Writer();  // finish()es, ignoring errors
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  void schema(const Schema& s);
  void channel(const Channel& c);
  void message(const Message& m);
  // Pushes what is buffered to the file, so a write that fails (a full disk) is seen now. Throws Error.
  void flush();
  // DataEnd, Footer and the closing magic; the file is complete after this. Throws Error.
  void finish();

 private:
  void record(std::uint8_t op, const std::string& body);
  std::string path_;
  std::FILE* file_ = nullptr;
  std::uint32_t crc_ = 0;  // of every byte written so far
  std::string scratch_;    // a message's body: reused, so a steady stream allocates nothing
};

struct Contents {
  std::string profile, library;                // the header's
  std::uint64_t chunks = 0;                    // Chunk records (an indexed file's); their messages are not read
  std::vector<std::string> chunk_compression;  // each chunk's ("" none, "zstd", "lz4")
  bool data_crc = false;                       // DataEnd carried a CRC (it matched)
  std::vector<Schema> schemas;
  std::vector<Channel> channels;
  std::vector<Message> messages;
  const Channel* channel(std::uint16_t id) const;
  const Schema* schema(std::uint16_t id) const;
};

// CRC-32 (zlib's) of `size` bytes, going on from `crc` (0 to start).
std::uint32_t crc32_update(std::uint32_t crc, const char* data, std::size_t size);

// Reads and checks a whole file. Throws Error "<path>: record <n> at byte <offset>: <why>".
Contents read(const std::string& path);
// The same for a file's bytes, named `path` in errors.
Contents parse(const std::string& data, const std::string& path);

}  // namespace facetrack::app::mcap

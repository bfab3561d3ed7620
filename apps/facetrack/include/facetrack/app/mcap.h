// MCAP files (https://mcap.dev/spec, format version 0): what `facetrack record` writes and
// `facetrack replay` reads. DDS-free.
//
// Inputs:  schemas (name, encoding, text), channels (topic, message encoding, schema) and
//          messages (channel, sequence, log and publish time in ns, payload bytes).
// Outputs: unchunked: <Magic><Header><Schema|Channel|Message ...><DataEnd><Footer><Magic>, which
//          readers stream. Chunked (what record writes, WriterOptions): <Magic><Header><Schema|
//          Channel ...><Chunk><MessageIndex per channel ...>...<DataEnd><summary: Schema, Channel,
//          Statistics, ChunkIndex per chunk><SummaryOffset per group><Footer><Magic>, each chunk's
//          records zstd- or lz4-compressed (or not), so a reader seeks by time through the chunk
//          indexes (Foxglove's McapIndexedReader). All integers little-endian. DataEnd holds the
//          CRC-32 of every byte before it, each chunk the CRC of its records uncompressed, and the
//          footer that of the summary, so a flipped bit anywhere is caught.
// Reading checks every record's framing and refuses, at the first bad byte, with where it is:
// a file that is not MCAP, a truncated file, a record that overruns the file or its own length,
// a message on a channel never declared, a CRC that does not match (0: none given), a chunk that
// does not decompress to its size, a summary that disagrees with the data (statistics, chunk
// indexes, schemas and channels).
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

struct WriterOptions {
  bool chunked = false;              // chunks, message indexes and a summary section
  std::string compression = "zstd";  // of each chunk: "zstd", "lz4" or "" (none)
  std::size_t chunk_size = 4 << 20;  // bytes of records, uncompressed, before a chunk is closed
};

// "zstd", "lz4" and "" (none), the compressions this writer and reader know.
bool known_compression(const std::string& name);

class Writer {
 public:
  // Creates (or truncates) `path` and writes the magic and the header. Throws Error.
  Writer(const std::string& path, const std::string& library, WriterOptions options = {});
  ~Writer();  // finish()es, ignoring errors
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  void schema(const Schema& s);
  void channel(const Channel& c);
  void message(const Message& m);
  // Pushes what is buffered to the file (a chunked file's open chunk too), so a write that fails
  // (a full disk) is seen now, and a crash loses at most what came since. Throws Error.
  void flush();
  // DataEnd, the summary (chunked), Footer and the closing magic; the file is complete after
  // this. Throws Error.
  void finish();
  // Bytes written to the file so far, and the open chunk's records (uncompressed).
  std::uint64_t size() const { return position_ + chunk_.size(); }
  // The first and last log time of the messages so far (0 and 0 before any).
  std::uint64_t first_time() const { return start_time_; }
  std::uint64_t last_time() const { return end_time_; }

 private:
  void record(std::uint8_t op, const std::string& body);
  void close_chunk();
  std::string path_;
  WriterOptions options_;
  std::FILE* file_ = nullptr;
  std::uint32_t crc_ = 0;       // of every byte written so far
  std::uint64_t position_ = 0;  // bytes written so far
  std::string scratch_;         // a message's body: reused, so a steady stream allocates nothing
  // Chunked: the open chunk's records, its times and per channel its messages' (log time,
  // offset); what the summary repeats.
  std::string chunk_;
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;
  std::map<std::uint16_t, std::string> chunk_index_;  // channel -> (log time, offset) entries
  std::string schemas_, channels_, chunk_indexes_;    // the summary's records, ready to write
  std::uint64_t messages_ = 0, start_time_ = 0, end_time_ = 0;
  std::uint16_t schema_count_ = 0;
  std::uint32_t channel_count_ = 0, chunk_count_ = 0;
  std::map<std::uint16_t, std::uint64_t> per_channel_;
};

struct Contents {
  std::string profile, library;                                // the header's
  std::uint64_t chunks = 0;                                    // Chunk records (their messages are read, in order)
  std::vector<std::string> chunk_compression;                  // each chunk's ("" none, "zstd", "lz4")
  std::uint64_t compressed_bytes = 0, uncompressed_bytes = 0;  // of the chunks' records
  bool data_crc = false;                                       // DataEnd carried a CRC (it matched)
  // The summary section: Statistics (its counts matched the messages read), a ChunkIndex per
  // chunk (each at a chunk), MessageIndex records after the chunks.
  bool statistics = false;
  std::uint64_t chunk_indexes = 0, message_indexes = 0;
  bool indexed() const { return statistics && chunks > 0 && chunk_indexes == chunks; }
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

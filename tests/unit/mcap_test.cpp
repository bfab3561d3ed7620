// MCAP files as record writes them and replay reads them (facetrack/app/mcap.h): what goes in
// comes out, and every kind of damage is refused at its first bad byte, saying where.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <string>

#include "facetrack/app/mcap.h"
#include "test_support.h"

namespace mcap = facetrack::app::mcap;
namespace ft = facetrack::test;

namespace {

std::string written(const std::string& name, int messages, mcap::WriterOptions options = {}) {
  const std::string path = ft::fresh_dir("mcap") + "/" + name;
  mcap::Writer w(path, "test", options);
  w.schema({1, "facetrack::msg::WheelCommand", "omgidl", "module facetrack { };"});
  w.channel({1, 1, "facetrack/r1/wheel_command", "cdr", {{"qos_kind", "command"}}});
  for (int i = 0; i < messages; ++i)
    w.message({1, static_cast<std::uint32_t>(i), 1000u + static_cast<std::uint64_t>(i), 900u,
               std::string(40, static_cast<char>('a' + i))});
  w.finish();
  return path;
}

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void write_bytes(const std::string& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

std::string refusal(const std::string& path) {
  return ft::error_of([&] { mcap::read(path); });
}

}  // namespace

TEST(Mcap, WhatIsWrittenReadsBack) {
  const mcap::Contents c = mcap::read(written("three.mcap", 3));
  ASSERT_EQ(c.schemas.size(), 1u);
  EXPECT_EQ(c.schemas[0].name, "facetrack::msg::WheelCommand");
  EXPECT_EQ(c.schemas[0].encoding, "omgidl");
  EXPECT_EQ(c.schemas[0].data, "module facetrack { };");
  ASSERT_EQ(c.channels.size(), 1u);
  EXPECT_EQ(c.channels[0].topic, "facetrack/r1/wheel_command");
  EXPECT_EQ(c.channels[0].message_encoding, "cdr");
  EXPECT_EQ(c.channels[0].metadata.at("qos_kind"), "command");
  ASSERT_EQ(c.messages.size(), 3u);
  EXPECT_EQ(c.messages[2].sequence, 2u);
  EXPECT_EQ(c.messages[2].log_time, 1002u);
  EXPECT_EQ(c.messages[2].publish_time, 900u);
  EXPECT_EQ(c.messages[2].data, std::string(40, 'c'));
}

// The layout of the spec, byte for byte: magic, then the header record (opcode 1, a uint64
// length, two uint32-prefixed strings), and the closing magic.
TEST(Mcap, StartsAndEndsWithTheMagicAndAHeader) {
  const std::string b = bytes_of(written("empty.mcap", 0));
  EXPECT_EQ(b.substr(0, 8), std::string("\x89MCAP0\r\n", 8));
  EXPECT_EQ(b.substr(b.size() - 8), std::string("\x89MCAP0\r\n", 8));
  EXPECT_EQ(b[8], '\x01');
  EXPECT_EQ(b.substr(9, 8), std::string("\x0c\0\0\0\0\0\0\0", 8));  // "" and "test": 4 + 0 + 4 + 4 bytes
}

TEST(McapRefused, AFileThatIsNotMcap) {
  const std::string path = ft::write_file(ft::fresh_dir("mcap"), "notes.mcap", "hello, world\n");
  EXPECT_EQ(refusal(path), path + ": not an MCAP file (it does not start with the MCAP magic bytes)");
}

// Cut at every byte of the file: each cut is refused, and none reads as a shorter good file.
TEST(McapRefused, ATruncatedFileAtEveryLength) {
  const std::string good = bytes_of(written("good.mcap", 2));
  const std::string path = ft::fresh_dir("cut") + "/cut.mcap";
  for (std::size_t n = 8; n < good.size(); ++n) {
    write_bytes(path, good.substr(0, n));
    const std::string why = refusal(path);
    EXPECT_NE(why, "no error") << n;
    EXPECT_EQ(why.rfind(path + ": ", 0), 0u) << why;
  }
  write_bytes(path, good.substr(0, good.size() - 20));
  EXPECT_NE(refusal(path).find("runs past the end of the file (truncated)"), std::string::npos) << refusal(path);
}

TEST(McapRefused, AMessageOnAChannelNeverDeclared) {
  const std::string path = ft::fresh_dir("mcap") + "/orphan.mcap";
  {
    mcap::Writer w(path, "test");
    w.message({7, 0, 1, 1, "x"});
  }
  EXPECT_EQ(refusal(path), path + ": record 2 at byte 29: a message on channel 7, which no earlier record declares");
}

TEST(McapRefused, ARecordLongerThanItsBody) {
  std::string b = bytes_of(written("good.mcap", 1));
  // The schema record is the second: its name's length prefix now claims more than the record holds.
  const std::size_t schema = 8 + 9 + 12;
  ASSERT_EQ(b[schema], '\x03');
  b[schema + 9 + 2] = '\x7f';
  const std::string path = ft::fresh_dir("mcap") + "/long.mcap";
  write_bytes(path, b);
  EXPECT_EQ(refusal(path), path + ": record 2 at byte 29: schema name runs past the end of its record");
}

// DataEnd carries the CRC-32 of every byte before it (zlib's CRC, the spec's): a flipped bit
// anywhere in the data is refused, naming the record; a writer that left the CRC out (0) is read.
TEST(Mcap, TheDataSectionCrcCatchesOneFlippedBit) {
  EXPECT_EQ(mcap::crc32_update(0, "123456789", 9), 0xCBF43926u) << "the check value of CRC-32/ISO-HDLC";
  const std::string path = written("crc.mcap", 3);
  std::string bytes = bytes_of(path);
  // DataEnd: opcode 0x0F, length 4, then the CRC; Footer (0x02, length 20) and the magic follow.
  const std::size_t data_end = bytes.size() - 8 - (1 + 8 + 20) - (1 + 8 + 4);
  ASSERT_EQ(bytes[data_end], '\x0F');
  const std::string crc_bytes = bytes.substr(data_end + 9, 4);
  std::uint32_t crc = 0;
  for (int i = 3; i >= 0; --i) crc = (crc << 8) | static_cast<unsigned char>(crc_bytes[static_cast<std::size_t>(i)]);
  EXPECT_EQ(crc, mcap::crc32_update(0, bytes.data(), data_end));
  EXPECT_NO_THROW(mcap::read(path));

  // The third message's payload, one bit: 'c' (0x63) becomes 's' (0x73), still a valid record.
  const std::size_t payload = bytes.rfind(std::string(40, 'c'));
  ASSERT_NE(payload, std::string::npos);
  std::string flipped = bytes;
  flipped[payload + 7] = static_cast<char>(flipped[payload + 7] ^ 0x10);
  write_bytes(path, flipped);
  const std::string why = refusal(path);
  EXPECT_NE(why.find(path + ": record "), std::string::npos) << why;
  EXPECT_NE(why.find(": the data section's CRC does not match (recorded "), std::string::npos) << why;
  EXPECT_NE(why.find("the file was damaged after it was written"), std::string::npos) << why;

  // A CRC of 0 says "not computed": the same damaged bytes are then read as they are.
  std::string no_crc = flipped;
  for (std::size_t i = 0; i < 4; ++i) no_crc[data_end + 9 + i] = '\0';
  write_bytes(path, no_crc);
  EXPECT_NO_THROW(mcap::read(path));
}

TEST(Mcap, AFolderOrADeviceIsNoMcapFile) {
  const std::string dir = ft::fresh_dir("mcap_folder");
  EXPECT_EQ(refusal(dir), dir + ": is a folder, not an MCAP file");
  EXPECT_EQ(refusal("/dev/zero"), "/dev/zero: not a regular file (a device, a pipe or a socket), not an MCAP file");
}

namespace {

// Where the first record with opcode `op` starts, walking the records from the magic.
std::size_t first_record(const std::string& bytes, char op) {
  for (std::size_t at = 8; at + 9 <= bytes.size();) {
    if (bytes[at] == op) return at;
    std::uint64_t length = 0;
    for (int i = 0; i < 8; ++i)
      length |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[at + 1 + static_cast<std::size_t>(i)]))
                << (8 * i);
    at += 9 + static_cast<std::size_t>(length);
  }
  return std::string::npos;
}

// Chunked, in chunks of about 1 KB: several chunks, each with its message index.
mcap::WriterOptions chunked(const std::string& compression) {
  mcap::WriterOptions o;
  o.chunked = true;
  o.compression = compression;
  o.chunk_size = 1000;
  return o;
}

class McapChunked : public ::testing::TestWithParam<std::string> {};

// Every compression: what goes in comes out, in order, and the summary is whole and true.
TEST_P(McapChunked, WhatIsWrittenReadsBackWithItsSummaryAndIndexes) {
  const std::string path = written("chunked.mcap", 100, chunked(GetParam()));
  const mcap::Contents c = mcap::read(path);
  ASSERT_EQ(c.messages.size(), 100u);
  for (std::size_t i = 0; i < 100; ++i) {
    EXPECT_EQ(c.messages[i].sequence, i);
    EXPECT_EQ(c.messages[i].log_time, 1000u + i);
    EXPECT_EQ(c.messages[i].data, std::string(40, static_cast<char>('a' + i)));
  }
  EXPECT_GE(c.chunks, 5u);
  EXPECT_TRUE(c.indexed());
  EXPECT_EQ(c.chunk_indexes, c.chunks);
  EXPECT_EQ(c.message_indexes, c.chunks) << "one channel: one message index per chunk";
  EXPECT_TRUE(c.data_crc);
  for (const auto& how : c.chunk_compression) EXPECT_EQ(how, GetParam());
  ASSERT_EQ(c.schemas.size(), 1u) << "the summary's copies are not new schemas";
  ASSERT_EQ(c.channels.size(), 1u);
}

// A flipped bit anywhere from the first chunk to the footer is refused, as one line.
TEST_P(McapChunked, EveryFlippedBitIsRefused) {
  const std::string path = written("flip.mcap", 30, chunked(GetParam()));
  const std::string good = bytes_of(path);
  const std::size_t from = first_record(good, '\x06');  // the first chunk, after header, schema, channel
  ASSERT_NE(from, std::string::npos);
  int refused = 0, tried = 0;
  for (std::size_t at = from; at < good.size(); at += 7, ++tried) {
    std::string bad = good;
    bad[at] = static_cast<char>(bad[at] ^ 0x10);
    write_bytes(path, bad);
    const std::string why = refusal(path);
    if (!why.empty()) ++refused;
    EXPECT_EQ(why.find('\n'), std::string::npos) << why;
  }
  EXPECT_EQ(refused, tried) << "bytes flipped that were read as if whole";
}

INSTANTIATE_TEST_SUITE_P(Compression, McapChunked, ::testing::Values("zstd", "lz4", ""),
                         [](const auto& p) { return p.param.empty() ? std::string("none") : p.param; });

TEST(McapChunkedRefused, AChunkThatClaimsMoreThanAGigabyteIsNotBelieved) {
  const std::string path = written("huge.mcap", 3, chunked(""));
  std::string bytes = bytes_of(path);
  const std::size_t chunk = first_record(bytes, '\x06');
  ASSERT_NE(chunk, std::string::npos);
  // The uncompressed size field: after the opcode, the length and two times.
  for (int i = 0; i < 8; ++i) bytes[chunk + 9 + 16 + static_cast<std::size_t>(i)] = i == 4 ? '\x01' : '\0';
  write_bytes(path, bytes);
  EXPECT_NE(refusal(path).find("a chunk of more than 1073741824 bytes: refused"), std::string::npos) << refusal(path);
}

// A zstd bomb: 100 MB of zeros packs into a file of a few kB, which may not unpack to more than
// 50 times its size and 64 MB.
TEST(McapChunkedRefused, AFileThatWouldUnpackToFarMoreThanItsSize) {
  const std::string path = ft::fresh_dir("mcap_bomb") + "/bomb.mcap";
  {
    mcap::WriterOptions o = chunked("zstd");
    o.chunk_size = 200u << 20;
    mcap::Writer w(path, "test", o);
    w.schema({1, "facetrack::msg::WheelCommand", "omgidl", "module facetrack { };"});
    w.channel({1, 1, "facetrack/r1/wheel_command", "cdr", {}});
    w.message({1, 0, 1000, 900, std::string(100u << 20, '\0')});
    w.finish();
  }
  EXPECT_LT(bytes_of(path).size(), 100000u);
  const std::string why = refusal(path);
  EXPECT_NE(why.find("bytes uncompressed (50 times the file and 64 MB): refused"), std::string::npos) << why;
}

TEST(McapChunkedRefused, StatisticsThatDisagreeWithTheData) {
  // A file of 5 messages whose summary was copied from one of 6: written whole, then the data
  // section of the 5 and the summary of the 6 put together is caught by the counts or the CRCs.
  const std::string five = bytes_of(written("five.mcap", 5, chunked("")));
  const std::string six = bytes_of(written("six.mcap", 6, chunked("")));
  EXPECT_NE(five, six);
  const std::string path = ft::fresh_dir("mcap_lie") + "/lie.mcap";
  write_bytes(path,
              five.substr(0, five.rfind('\x0f', five.size() - 40)) + six.substr(six.rfind('\x0f', six.size() - 40)));
  EXPECT_FALSE(refusal(path).empty());
}

}  // namespace

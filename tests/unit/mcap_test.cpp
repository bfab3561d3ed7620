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

std::string written(const std::string& name, int messages) {
  const std::string path = ft::fresh_dir("mcap") + "/" + name;
  mcap::Writer w(path, "test");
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

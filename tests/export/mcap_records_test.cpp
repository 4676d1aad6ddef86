// The MCAP records byte for byte as the specification lays them out, and CRC-32 against its
// published check values.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "server/export/mcap/crc32.hpp"
#include "server/export/mcap/records.hpp"
#include "tests/export/mcap_test_reader.hpp"

namespace krhr::mcap {
namespace {

// Little-endian bytes of `value` as a string, for building expected records by hand.
std::string le(std::uint64_t value, int bytes) {
  std::string s;
  for (int i = 0; i < bytes; ++i)
    s.push_back(static_cast<char>((value >> (8 * i)) & 0xFF));
  return s;
}
std::string u8(std::uint64_t v) {
  return le(v, 1);
}
std::string u16(std::uint64_t v) {
  return le(v, 2);
}
std::string u32(std::uint64_t v) {
  return le(v, 4);
}
std::string u64(std::uint64_t v) {
  return le(v, 8);
}
std::string str(const std::string& s) {
  return u32(s.size()) + s;
}
std::string record(std::uint8_t op, const std::string& content) {
  return u8(op) + u64(content.size()) + content;
}
template <typename R>
std::string bytes_of(const R& r) {
  std::string out;
  append(out, r);
  return out;
}

TEST(McapCrc32, MatchesThePublishedCheckValues) {
  EXPECT_EQ(Crc32::of(""), 0x00000000u);
  EXPECT_EQ(Crc32::of("a"), 0xE8B7BE43u);
  EXPECT_EQ(Crc32::of("123456789"), 0xCBF43926u);
  EXPECT_EQ(Crc32::of("The quick brown fox jumps over the lazy dog"), 0x414FA339u);
}

TEST(McapCrc32, PiecewiseUpdatesEqualOneUpdateAndTheBitwiseDefinition) {
  std::mt19937 rng(7);
  std::string data(10007, '\0');
  for (char& c : data)
    c = static_cast<char>(rng());
  for (const std::size_t split : {0u, 1u, 3u, 4u, 5u, 4096u, 10006u}) {
    Crc32 crc;
    crc.update(std::string_view(data).substr(0, split));
    crc.update(std::string_view(data).substr(split));
    EXPECT_EQ(crc.value(), test::crc32_reference(data)) << "split at " << split;
  }
}

TEST(McapRecords, MagicIsTheEightSpecifiedBytes) {
  EXPECT_EQ(kMagic, std::string("\x89MCAP0\r\n", 8));
}

TEST(McapRecords, HeaderAndFooterAreLaidOutAsSpecified) {
  EXPECT_EQ(bytes_of(Header{"", "krhr"}), record(0x01, str("") + str("krhr")));
  const std::string footer = bytes_of(Footer{0x1122334455667788u, 42, 0xDEADBEEFu});
  EXPECT_EQ(footer, record(0x02, u64(0x1122334455667788u) + u64(42) + u32(0xDEADBEEFu)));
  EXPECT_EQ(footer.size(), kFooterRecordBytes);
  // Spelled out once completely: opcode, uint64 length 20, then the fields.
  EXPECT_EQ(bytes_of(Footer{1, 2, 3}), std::string("\x02\x14\0\0\0\0\0\0\0"
                                                   "\x01\0\0\0\0\0\0\0"
                                                   "\x02\0\0\0\0\0\0\0"
                                                   "\x03\0\0\0",
                                                   29));
}

TEST(McapRecords, SchemaAndChannelCarryTheirStringsAndMap) {
  EXPECT_EQ(bytes_of(Schema{3, "krhr.Pose", "jsonschema", "{}"}),
            record(0x03, u16(3) + str("krhr.Pose") + str("jsonschema") + str("{}")));
  Channel c{5, 3, "/krhr/pose", "json", {{"k", "v"}, {"unit", "m"}}};
  const std::string map = str("k") + str("v") + str("unit") + str("m");
  EXPECT_EQ(bytes_of(c), record(0x04, u16(5) + u16(3) + str("/krhr/pose") + str("json") +
                                          u32(map.size()) + map));
  EXPECT_EQ(bytes_of(Channel{1, 0, "/t", "json", {}}),
            record(0x04, u16(1) + u16(0) + str("/t") + str("json") + u32(0)));
}

TEST(McapRecords, MessageDataIsTheRestOfTheRecord) {
  const std::string data = "{\"t\":1}";
  EXPECT_EQ(bytes_of(Message{2, 7, 0x0102030405060708u, 9, data}),
            record(0x05, u16(2) + u32(7) + u64(0x0102030405060708u) + u64(9) + data));
}

TEST(McapRecords, ChunkCarriesAUint64PrefixedRecordsField) {
  const std::string records = "abc";
  EXPECT_EQ(
      bytes_of(Chunk{10, 20, 3, 0xCAFEF00Du, "zstd", records}),
      record(0x06, u64(10) + u64(20) + u64(3) + u32(0xCAFEF00Du) + str("zstd") + u64(3) + "abc"));
}

TEST(McapRecords, IndexesAreArraysAndMapsWithByteLengths) {
  EXPECT_EQ(bytes_of(MessageIndex{4, {{5, 0}, {6, 31}}}),
            record(0x07, u16(4) + u32(32) + u64(5) + u64(0) + u64(6) + u64(31)));
  ChunkIndex ci;
  ci.message_start_time = 1;
  ci.message_end_time = 2;
  ci.chunk_start_offset = 100;
  ci.chunk_length = 50;
  ci.message_index_offsets = {{1, 150}, {2, 190}};
  ci.message_index_length = 80;
  ci.compression = "zstd";
  ci.compressed_size = 20;
  ci.uncompressed_size = 60;
  EXPECT_EQ(bytes_of(ci),
            record(0x08, u64(1) + u64(2) + u64(100) + u64(50) + u32(20) + u16(1) + u64(150) +
                             u16(2) + u64(190) + u64(80) + str("zstd") + u64(20) + u64(60)));
  EXPECT_EQ(bytes_of(MetadataIndex{300, 40, "notes"}),
            record(0x0D, u64(300) + u64(40) + str("notes")));
  EXPECT_EQ(bytes_of(SummaryOffset{Opcode::kChunkIndex, 1000, 200}),
            record(0x0E, u8(0x08) + u64(1000) + u64(200)));
}

TEST(McapRecords, StatisticsMetadataAndDataEndAreLaidOutAsSpecified) {
  Statistics s;
  s.message_count = 9;
  s.schema_count = 2;
  s.channel_count = 3;
  s.attachment_count = 0;
  s.metadata_count = 1;
  s.chunk_count = 4;
  s.message_start_time = 11;
  s.message_end_time = 12;
  s.channel_message_counts = {{1, 5}, {3, 4}};
  EXPECT_EQ(bytes_of(s),
            record(0x0B, u64(9) + u16(2) + u32(3) + u32(0) + u32(1) + u32(4) + u64(11) + u64(12) +
                             u32(20) + u16(1) + u64(5) + u16(3) + u64(4)));
  EXPECT_EQ(bytes_of(Metadata{"notes", {{"text", "hi"}}}),
            record(0x0C, str("notes") + u32(14) + str("text") + str("hi")));
  EXPECT_EQ(bytes_of(DataEnd{0xAABBCCDDu}),
            std::string("\x0F\x04\0\0\0\0\0\0\0\xDD\xCC\xBB\xAA", 13));
}

}  // namespace
}  // namespace krhr::mcap

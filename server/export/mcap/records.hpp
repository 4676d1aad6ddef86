#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace krhr::mcap {

// The records of the MCAP format, version 0 (https://mcap.dev/spec), and their serialisation:
// every record is <opcode: uint8><content length: uint64><content>, integers little-endian,
// a String is <uint32 byte length><UTF-8>, a Map or an Array is <uint32 byte length><entries>,
// a Timestamp is uint64 nanoseconds (here: since the Unix epoch).

// "\x89MCAP0\r\n": the first and the last 8 bytes of every file.
inline constexpr std::string_view kMagic{"\x89MCAP0\r\n", 8};

enum class Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

// Map<string, string>, serialised in this order (keys must be unique).
using KeyValues = std::vector<std::pair<std::string, std::string>>;

struct Header {
  std::string profile;  // "" or a well-known profile (ros1, ros2); custom ones start with "x-"
  std::string library;  // who wrote the file
};

struct Footer {
  std::uint64_t summary_start = 0;         // file offset of the summary section; 0: none
  std::uint64_t summary_offset_start = 0;  // file offset of the summary offset section; 0: none
  std::uint32_t summary_crc = 0;           // summary start .. this record's summary_offset_start
};

struct Schema {
  std::uint16_t id = 0;  // never 0
  std::string name;
  std::string encoding;  // e.g. "jsonschema"
  std::string data;
};

struct Channel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;  // 0: no schema
  std::string topic;
  std::string message_encoding;  // e.g. "json"
  KeyValues metadata;
};

struct Message {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0;
  std::uint64_t publish_time = 0;
  std::string_view data;
};

struct Chunk {
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::uint64_t uncompressed_size = 0;
  std::uint32_t uncompressed_crc = 0;  // CRC-32 of the uncompressed records; 0: not checked
  std::string compression;             // "zstd", "lz4" or "" (none)
  std::string_view records;            // compressed as `compression` says
};

// (log_time, offset of the message record in the uncompressed chunk records)
using MessageIndexEntry = std::pair<std::uint64_t, std::uint64_t>;

struct MessageIndex {
  std::uint16_t channel_id = 0;
  std::vector<MessageIndexEntry> records;
};

struct ChunkIndex {
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::uint64_t chunk_start_offset = 0;
  std::uint64_t chunk_length = 0;  // the whole chunk record, opcode and length included
  std::vector<std::pair<std::uint16_t, std::uint64_t>>
      message_index_offsets;               // channel -> file offset
  std::uint64_t message_index_length = 0;  // all message index records after the chunk
  std::string compression;
  std::uint64_t compressed_size = 0;
  std::uint64_t uncompressed_size = 0;
};

struct Statistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0;
  std::uint32_t attachment_count = 0;
  std::uint32_t metadata_count = 0;
  std::uint32_t chunk_count = 0;
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::vector<std::pair<std::uint16_t, std::uint64_t>> channel_message_counts;
};

struct Metadata {
  std::string name;
  KeyValues metadata;
};

struct MetadataIndex {
  std::uint64_t offset = 0;
  std::uint64_t length = 0;  // the whole record, opcode and length included
  std::string name;
};

struct SummaryOffset {
  Opcode group_opcode = Opcode::kSchema;
  std::uint64_t group_start = 0;
  std::uint64_t group_length = 0;
};

struct DataEnd {
  std::uint32_t data_section_crc = 0;  // every byte of the file before this record; 0: none
};

// Each appends the whole record (opcode, length, content) to `out`.
void append(std::string& out, const Header& r);
void append(std::string& out, const Footer& r);
void append(std::string& out, const Schema& r);
void append(std::string& out, const Channel& r);
void append(std::string& out, const Message& r);
void append(std::string& out, const Chunk& r);
void append(std::string& out, const MessageIndex& r);
void append(std::string& out, const ChunkIndex& r);
void append(std::string& out, const Statistics& r);
void append(std::string& out, const Metadata& r);
void append(std::string& out, const MetadataIndex& r);
void append(std::string& out, const SummaryOffset& r);
void append(std::string& out, const DataEnd& r);

// Bytes of a Footer record (opcode, length, 8 + 8 + 4): the last record, at a fixed distance from
// the end of the file.
inline constexpr std::size_t kFooterRecordBytes = 1 + 8 + 20;

}  // namespace krhr::mcap

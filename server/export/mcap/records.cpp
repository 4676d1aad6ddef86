#include "server/export/mcap/records.hpp"

#include <limits>
#include <stdexcept>

namespace krhr::mcap {

namespace {

template <typename T>
void put(std::string& out, T value) {
  static_assert(std::is_unsigned_v<T>);
  for (std::size_t i = 0; i < sizeof(T); ++i)
    out.push_back(static_cast<char>(static_cast<std::uint8_t>(value >> (8 * i))));
}

// Overwrites the uint32 or uint64 at `at` (a length prefix reserved before its content).
template <typename T>
void put_at(std::string& out, std::size_t at, T value) {
  for (std::size_t i = 0; i < sizeof(T); ++i)
    out[at + i] = static_cast<char>(static_cast<std::uint8_t>(value >> (8 * i)));
}

std::uint32_t length32(std::size_t n, const char* what) {
  if (n > std::numeric_limits<std::uint32_t>::max()) {
    throw std::length_error(std::string("MCAP: ") + what + " of " + std::to_string(n) +
                            " bytes exceeds the format's uint32 length");
  }
  return static_cast<std::uint32_t>(n);
}

void put_string(std::string& out, std::string_view s) {
  put(out, length32(s.size(), "a string"));
  out.append(s);
}

// A uint32 byte length, then what `fill` appends.
template <typename Fill>
void put_prefixed32(std::string& out, const char* what, Fill&& fill) {
  const std::size_t at = out.size();
  put(out, std::uint32_t{0});
  fill();
  put_at(out, at, length32(out.size() - at - 4, what));
}

void put_key_values(std::string& out, const KeyValues& map) {
  put_prefixed32(out, "a map", [&] {
    for (const auto& [key, value] : map) {
      put_string(out, key);
      put_string(out, value);
    }
  });
}

template <typename Key>
void put_u64_map(std::string& out, const std::vector<std::pair<Key, std::uint64_t>>& map) {
  put_prefixed32(out, "a map", [&] {
    for (const auto& [key, value] : map) {
      put(out, key);
      put(out, value);
    }
  });
}

// <opcode><uint64 length><content by `fill`>.
template <typename Fill>
void record(std::string& out, Opcode op, Fill&& fill) {
  out.push_back(static_cast<char>(op));
  const std::size_t at = out.size();
  put(out, std::uint64_t{0});
  fill();
  put_at(out, at, static_cast<std::uint64_t>(out.size() - at - 8));
}

}  // namespace

void append(std::string& out, const Header& r) {
  record(out, Opcode::kHeader, [&] {
    put_string(out, r.profile);
    put_string(out, r.library);
  });
}

void append(std::string& out, const Footer& r) {
  record(out, Opcode::kFooter, [&] {
    put(out, r.summary_start);
    put(out, r.summary_offset_start);
    put(out, r.summary_crc);
  });
}

void append(std::string& out, const Schema& r) {
  record(out, Opcode::kSchema, [&] {
    put(out, r.id);
    put_string(out, r.name);
    put_string(out, r.encoding);
    put_string(out, r.data);  // uint32 length-prefixed bytes
  });
}

void append(std::string& out, const Channel& r) {
  record(out, Opcode::kChannel, [&] {
    put(out, r.id);
    put(out, r.schema_id);
    put_string(out, r.topic);
    put_string(out, r.message_encoding);
    put_key_values(out, r.metadata);
  });
}

void append(std::string& out, const Message& r) {
  record(out, Opcode::kMessage, [&] {
    put(out, r.channel_id);
    put(out, r.sequence);
    put(out, r.log_time);
    put(out, r.publish_time);
    out.append(r.data);  // the rest of the record
  });
}

void append(std::string& out, const Chunk& r) {
  record(out, Opcode::kChunk, [&] {
    put(out, r.message_start_time);
    put(out, r.message_end_time);
    put(out, r.uncompressed_size);
    put(out, r.uncompressed_crc);
    put_string(out, r.compression);
    put(out, static_cast<std::uint64_t>(r.records.size()));  // uint64 length-prefixed bytes
    out.append(r.records);
  });
}

void append(std::string& out, const MessageIndex& r) {
  record(out, Opcode::kMessageIndex, [&] {
    put(out, r.channel_id);
    put_prefixed32(out, "a message index", [&] {
      for (const auto& [log_time, offset] : r.records) {
        put(out, log_time);
        put(out, offset);
      }
    });
  });
}

void append(std::string& out, const ChunkIndex& r) {
  record(out, Opcode::kChunkIndex, [&] {
    put(out, r.message_start_time);
    put(out, r.message_end_time);
    put(out, r.chunk_start_offset);
    put(out, r.chunk_length);
    put_u64_map(out, r.message_index_offsets);
    put(out, r.message_index_length);
    put_string(out, r.compression);
    put(out, r.compressed_size);
    put(out, r.uncompressed_size);
  });
}

void append(std::string& out, const Statistics& r) {
  record(out, Opcode::kStatistics, [&] {
    put(out, r.message_count);
    put(out, r.schema_count);
    put(out, r.channel_count);
    put(out, r.attachment_count);
    put(out, r.metadata_count);
    put(out, r.chunk_count);
    put(out, r.message_start_time);
    put(out, r.message_end_time);
    put_u64_map(out, r.channel_message_counts);
  });
}

void append(std::string& out, const Metadata& r) {
  record(out, Opcode::kMetadata, [&] {
    put_string(out, r.name);
    put_key_values(out, r.metadata);
  });
}

void append(std::string& out, const MetadataIndex& r) {
  record(out, Opcode::kMetadataIndex, [&] {
    put(out, r.offset);
    put(out, r.length);
    put_string(out, r.name);
  });
}

void append(std::string& out, const SummaryOffset& r) {
  record(out, Opcode::kSummaryOffset, [&] {
    put(out, static_cast<std::uint8_t>(r.group_opcode));
    put(out, r.group_start);
    put(out, r.group_length);
  });
}

void append(std::string& out, const DataEnd& r) {
  record(out, Opcode::kDataEnd, [&] { put(out, r.data_section_crc); });
}

}  // namespace krhr::mcap

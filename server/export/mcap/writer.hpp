#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "server/export/mcap/crc32.hpp"
#include "server/export/mcap/records.hpp"

namespace krhr::mcap {

class ZstdCompressor;

struct WriterOptions {
  std::string profile;  // Header.profile: "" or "x-..." for a custom one
  std::string library;  // Header.library
  // A chunk closes once its uncompressed records reach this many bytes (readers seek to chunks:
  // smaller means finer seeking, larger compresses better).
  std::size_t chunk_bytes = 1024 * 1024;
  int zstd_level = 3;  // 1..19; 0: chunks uncompressed
};

// Writes an MCAP file as a stream of bytes that the caller takes piece by piece
// (take_output()), so a file of any size passes through a bounded buffer: one chunk.
//
// Layout: magic, Header; Schema and Channel records and Metadata in the data section; messages
// in chunks (zstd), each chunk followed by one Message Index per channel in it; Data End (CRC of
// everything before it); the summary (Schemas, Channels, Statistics, Metadata Indexes, Chunk
// Indexes, grouped by opcode); one Summary Offset per group; the Footer (summary CRC); magic.
// Every chunk carries the CRC-32 of its uncompressed records.
class Writer {
 public:
  explicit Writer(WriterOptions options);
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // Returns the new schema's id (1, 2, ...).
  std::uint16_t add_schema(std::string_view name, std::string_view encoding, std::string_view data);
  // Returns the new channel's id (1, 2, ...). `schema_id` 0: none. std::invalid_argument for an
  // unknown schema or an empty topic.
  std::uint16_t add_channel(std::uint16_t schema_id, std::string_view topic,
                            std::string_view message_encoding, KeyValues metadata = {});
  void add_metadata(std::string_view name, KeyValues metadata);
  // std::invalid_argument for an unknown channel.
  void add_message(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
                   std::uint64_t publish_time, std::string_view data);
  // Closes the file: nothing may be added after it (std::logic_error). Idempotent.
  void finish();

  // The bytes produced since the previous call, in file order.
  [[nodiscard]] std::string take_output();
  [[nodiscard]] std::size_t pending_bytes() const noexcept { return out_.size(); }
  // Produced so far, taken or not (after finish(): the file's size).
  [[nodiscard]] std::uint64_t bytes_written() const noexcept { return offset_ + out_.size(); }
  [[nodiscard]] const Statistics& statistics() const noexcept { return stats_; }
  [[nodiscard]] bool finished() const noexcept { return finished_; }

 private:
  template <typename Record>
  void write_data(const Record& record);
  void close_chunk();
  void require_open() const;

  WriterOptions options_;
  std::unique_ptr<ZstdCompressor> zstd_;
  std::string out_;           // produced, not yet taken
  std::uint64_t offset_ = 0;  // file offset of out_[0]
  Crc32 data_crc_;            // the data section so far (from the magic on)
  bool finished_ = false;

  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::vector<MetadataIndex> metadata_indexes_;
  std::vector<ChunkIndex> chunk_indexes_;
  std::vector<std::uint64_t> channel_counts_;  // by channel id
  Statistics stats_;

  // The open chunk.
  std::string chunk_records_;
  std::string compressed_;
  std::uint64_t chunk_start_time_ = 0;
  std::uint64_t chunk_end_time_ = 0;
  std::vector<std::vector<MessageIndexEntry>> chunk_index_;  // by channel id
};

}  // namespace krhr::mcap

#include "server/export/mcap/writer.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <utility>

#include "server/export/mcap/zstd_compressor.hpp"

namespace krhr::mcap {

Writer::Writer(WriterOptions options) : options_(std::move(options)) {
  if (options_.zstd_level != 0) zstd_ = std::make_unique<ZstdCompressor>(options_.zstd_level);
  if (options_.chunk_bytes == 0) throw std::invalid_argument("MCAP: chunk_bytes must be > 0");
  out_.append(kMagic);
  append(out_, Header{options_.profile, options_.library});
  data_crc_.update(out_);
  channel_counts_.push_back(0);  // ids start at 1
  chunk_index_.emplace_back();
}

Writer::~Writer() = default;

void Writer::require_open() const {
  if (finished_) throw std::logic_error("MCAP: the file is finished; nothing may be added");
}

template <typename Record>
void Writer::write_data(const Record& record) {
  const std::size_t before = out_.size();
  append(out_, record);
  data_crc_.update(std::string_view(out_).substr(before));
}

std::uint16_t Writer::add_schema(std::string_view name, std::string_view encoding,
                                 std::string_view data) {
  require_open();
  if (schemas_.size() >= std::numeric_limits<std::uint16_t>::max()) {
    throw std::length_error("MCAP: at most 65535 schemas");
  }
  close_chunk();  // schemas and channels go to the data section, between chunks
  Schema s{static_cast<std::uint16_t>(schemas_.size() + 1), std::string(name),
           std::string(encoding), std::string(data)};
  write_data(s);
  schemas_.push_back(std::move(s));
  stats_.schema_count = static_cast<std::uint16_t>(schemas_.size());
  return schemas_.back().id;
}

std::uint16_t Writer::add_channel(std::uint16_t schema_id, std::string_view topic,
                                  std::string_view message_encoding, KeyValues metadata) {
  require_open();
  if (schema_id > schemas_.size()) {
    throw std::invalid_argument("MCAP: channel '" + std::string(topic) + "' names schema " +
                                std::to_string(schema_id) + ", which was not added");
  }
  if (topic.empty()) throw std::invalid_argument("MCAP: a channel needs a topic");
  if (channels_.size() >= std::numeric_limits<std::uint16_t>::max()) {
    throw std::length_error("MCAP: at most 65535 channels");
  }
  close_chunk();
  Channel c{static_cast<std::uint16_t>(channels_.size() + 1), schema_id, std::string(topic),
            std::string(message_encoding), std::move(metadata)};
  write_data(c);
  channels_.push_back(std::move(c));
  channel_counts_.push_back(0);
  chunk_index_.emplace_back();
  stats_.channel_count = static_cast<std::uint32_t>(channels_.size());
  return channels_.back().id;
}

void Writer::add_metadata(std::string_view name, KeyValues metadata) {
  require_open();
  close_chunk();
  const std::uint64_t at = bytes_written();
  write_data(Metadata{std::string(name), std::move(metadata)});
  metadata_indexes_.push_back({at, bytes_written() - at, std::string(name)});
  stats_.metadata_count = static_cast<std::uint32_t>(metadata_indexes_.size());
}

void Writer::add_message(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
                         std::uint64_t publish_time, std::string_view data) {
  require_open();
  if (channel_id == 0 || channel_id > channels_.size()) {
    throw std::invalid_argument("MCAP: a message on channel " + std::to_string(channel_id) +
                                ", which was not added");
  }
  if (chunk_records_.empty()) {
    chunk_start_time_ = log_time;
    chunk_end_time_ = log_time;
  }
  chunk_start_time_ = std::min(chunk_start_time_, log_time);
  chunk_end_time_ = std::max(chunk_end_time_, log_time);
  chunk_index_[channel_id].emplace_back(log_time, chunk_records_.size());
  append(chunk_records_, Message{channel_id, sequence, log_time, publish_time, data});

  if (stats_.message_count == 0) {
    stats_.message_start_time = log_time;
    stats_.message_end_time = log_time;
  }
  ++stats_.message_count;
  ++channel_counts_[channel_id];
  stats_.message_start_time = std::min(stats_.message_start_time, log_time);
  stats_.message_end_time = std::max(stats_.message_end_time, log_time);
  if (chunk_records_.size() >= options_.chunk_bytes) close_chunk();
}

void Writer::close_chunk() {
  if (chunk_records_.empty()) return;
  Chunk chunk;
  chunk.message_start_time = chunk_start_time_;
  chunk.message_end_time = chunk_end_time_;
  chunk.uncompressed_size = chunk_records_.size();
  chunk.uncompressed_crc = Crc32::of(chunk_records_);
  if (zstd_) {
    zstd_->compress(chunk_records_, compressed_);
    chunk.compression = "zstd";
    chunk.records = compressed_;
  } else {
    chunk.records = chunk_records_;
  }
  ChunkIndex index;
  index.message_start_time = chunk.message_start_time;
  index.message_end_time = chunk.message_end_time;
  index.chunk_start_offset = bytes_written();
  index.compression = chunk.compression;
  index.compressed_size = chunk.records.size();
  index.uncompressed_size = chunk.uncompressed_size;
  write_data(chunk);
  index.chunk_length = bytes_written() - index.chunk_start_offset;

  const std::uint64_t indexes_start = bytes_written();
  for (std::size_t id = 1; id < chunk_index_.size(); ++id) {
    std::vector<MessageIndexEntry>& entries = chunk_index_[id];
    if (entries.empty()) continue;
    index.message_index_offsets.emplace_back(static_cast<std::uint16_t>(id), bytes_written());
    MessageIndex message_index{static_cast<std::uint16_t>(id), std::move(entries)};
    write_data(message_index);
    entries = std::move(message_index.records);  // keep the capacity for the next chunk
    entries.clear();
  }
  index.message_index_length = bytes_written() - indexes_start;
  chunk_indexes_.push_back(std::move(index));
  stats_.chunk_count = static_cast<std::uint32_t>(chunk_indexes_.size());
  chunk_records_.clear();
}

void Writer::finish() {
  if (finished_) return;
  close_chunk();
  append(out_, DataEnd{data_crc_.value()});
  finished_ = true;

  stats_.channel_message_counts.clear();
  for (std::size_t id = 1; id < channel_counts_.size(); ++id) {
    stats_.channel_message_counts.emplace_back(static_cast<std::uint16_t>(id), channel_counts_[id]);
  }
  // The summary section, grouped by opcode, and a Summary Offset per group.
  const std::uint64_t summary_start = bytes_written();
  const std::size_t summary_at = out_.size();
  std::vector<SummaryOffset> groups;
  const auto group = [&](Opcode op, const auto& records) {
    if (records.empty()) return;
    const std::uint64_t start = bytes_written();
    for (const auto& r : records)
      append(out_, r);
    groups.push_back({op, start, bytes_written() - start});
  };
  group(Opcode::kSchema, schemas_);
  group(Opcode::kChannel, channels_);
  group(Opcode::kStatistics, std::vector<Statistics>{stats_});
  group(Opcode::kMetadataIndex, metadata_indexes_);
  group(Opcode::kChunkIndex, chunk_indexes_);
  const std::uint64_t summary_offset_start = bytes_written();
  for (const SummaryOffset& g : groups)
    append(out_, g);

  Footer footer;
  footer.summary_start = summary_offset_start > summary_start ? summary_start : 0;
  footer.summary_offset_start = bytes_written() > summary_offset_start ? summary_offset_start : 0;
  append(out_, footer);
  // The summary CRC covers the summary, the summary offsets and the footer up to its CRC field.
  const std::size_t crc_at = out_.size() - 4;
  const std::uint32_t crc =
      Crc32::of(std::string_view(out_).substr(summary_at, crc_at - summary_at));
  for (std::size_t i = 0; i < 4; ++i)
    out_[crc_at + i] = static_cast<char>(static_cast<std::uint8_t>(crc >> (8 * i)));
  out_.append(kMagic);
}

std::string Writer::take_output() {
  std::string taken;
  taken.swap(out_);
  offset_ += taken.size();
  return taken;
}

}  // namespace krhr::mcap

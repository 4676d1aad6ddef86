#pragma once

// A small MCAP reader for the tests, written from the specification independently of the
// writer (its own CRC, its own parsing): it walks a whole file, checks every structural rule and
// checksum the writer promises, and returns what the file holds. Failures are gtest failures.

#include <gtest/gtest.h>
#include <zstd.h>

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace krhr::mcap::test {

// CRC-32 bit by bit from its definition (reflected 0xEDB88320, initial and final 0xFFFFFFFF).
inline std::uint32_t crc32_reference(std::string_view data) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (const char ch : data) {
    c ^= static_cast<unsigned char>(ch);
    for (int k = 0; k < 8; ++k)
      c = (c & 1u) != 0 ? (c >> 1) ^ 0xEDB88320u : c >> 1;
  }
  return ~c;
}

// Reads little-endian fields from a byte range; throws when it runs past the end.
class Fields {
 public:
  explicit Fields(std::string_view bytes) : bytes_(bytes) {}
  template <typename T>
  T get() {
    need(sizeof(T));
    T v = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i)
      v |= static_cast<T>(static_cast<T>(static_cast<unsigned char>(bytes_[at_ + i])) << (8 * i));
    at_ += sizeof(T);
    return v;
  }
  std::string_view bytes(std::size_t n) {
    need(n);
    const auto s = bytes_.substr(at_, n);
    at_ += n;
    return s;
  }
  std::string string() { return std::string(bytes(get<std::uint32_t>())); }
  std::map<std::string, std::string> string_map() {
    Fields m(bytes(get<std::uint32_t>()));
    std::map<std::string, std::string> out;
    while (!m.done()) {
      std::string k = m.string();
      out[k] = m.string();
    }
    return out;
  }
  std::map<std::uint16_t, std::uint64_t> u16_u64_map() {
    Fields m(bytes(get<std::uint32_t>()));
    std::map<std::uint16_t, std::uint64_t> out;
    while (!m.done()) {
      const auto k = m.get<std::uint16_t>();
      out[k] = m.get<std::uint64_t>();
    }
    return out;
  }
  std::string_view rest() { return bytes(bytes_.size() - at_); }
  [[nodiscard]] bool done() const { return at_ == bytes_.size(); }

 private:
  void need(std::size_t n) const {
    if (at_ + n > bytes_.size()) throw std::out_of_range("MCAP test reader: record too short");
  }
  std::string_view bytes_;
  std::size_t at_ = 0;
};

struct Record {
  std::uint8_t op = 0;
  std::uint64_t offset = 0;  // of the opcode, in its byte range
  std::uint64_t length = 0;  // opcode + length + content
  std::string_view content;
};

// The records of a byte range (a data section, chunk records): <op><u64 len><content>...
inline std::vector<Record> records_of(std::string_view bytes, std::uint64_t base = 0) {
  std::vector<Record> out;
  std::size_t at = 0;
  while (at < bytes.size()) {
    Fields f(bytes.substr(at));
    Record r;
    r.op = f.get<std::uint8_t>();
    const auto n = f.get<std::uint64_t>();
    r.content = f.bytes(n);
    r.offset = base + at;
    r.length = 9 + n;
    out.push_back(r);
    at += r.length;
  }
  return out;
}

struct ReadMessage {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0;
  std::uint64_t publish_time = 0;
  std::string data;
};

struct ReadChannel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;
  std::string topic;
  std::string encoding;
};

struct ReadSchema {
  std::uint16_t id = 0;
  std::string name, encoding, data;
};

struct ReadFile {
  std::string profile, library;
  std::map<std::uint16_t, ReadSchema> schemas;
  std::map<std::uint16_t, ReadChannel> channels;
  std::map<std::string, std::map<std::string, std::string>> metadata;
  std::vector<ReadMessage> messages;  // in file order
  std::uint64_t chunk_count = 0;
  std::uint64_t statistics_messages = 0;
  std::map<std::uint16_t, std::uint64_t> statistics_channel_counts;

  [[nodiscard]] const ReadChannel* channel(const std::string& topic) const {
    for (const auto& [id, c] : channels) {
      if (c.topic == topic) return &c;
    }
    return nullptr;
  }
  [[nodiscard]] std::vector<const ReadMessage*> on(const std::string& topic) const {
    std::vector<const ReadMessage*> out;
    const ReadChannel* c = channel(topic);
    for (const ReadMessage& m : messages) {
      if (c != nullptr && m.channel_id == c->id) out.push_back(&m);
    }
    return out;
  }
};

inline ReadMessage parse_message(std::string_view content) {
  Fields f(content);
  ReadMessage m;
  m.channel_id = f.get<std::uint16_t>();
  m.sequence = f.get<std::uint32_t>();
  m.log_time = f.get<std::uint64_t>();
  m.publish_time = f.get<std::uint64_t>();
  m.data = std::string(f.rest());
  return m;
}

// Reads and checks the whole file (ADD_FAILURE for every broken rule).
inline ReadFile read_and_check(const std::string& file) {
  ReadFile out;
  const std::string_view magic("\x89MCAP0\r\n", 8);
  if (file.size() < 8 + 29 + 8 || file.substr(0, 8) != magic ||
      file.substr(file.size() - 8) != magic) {
    ADD_FAILURE() << "no MCAP magic at both ends";
    return out;
  }
  // Footer at a fixed distance from the end.
  Fields footer(std::string_view(file).substr(file.size() - 8 - 29, 29));
  EXPECT_EQ(footer.get<std::uint8_t>(), 0x02);
  EXPECT_EQ(footer.get<std::uint64_t>(), 20u);
  const auto summary_start = footer.get<std::uint64_t>();
  const auto summary_offset_start = footer.get<std::uint64_t>();
  const auto summary_crc = footer.get<std::uint32_t>();
  const std::uint64_t footer_at = file.size() - 8 - 29;
  EXPECT_GT(summary_start, 0u);
  EXPECT_EQ(summary_crc, crc32_reference(std::string_view(file).substr(
                             summary_start, footer_at + 1 + 8 + 16 - summary_start)));

  // The data section: Header first, Data End last (with the CRC of everything before it).
  const std::vector<Record> data =
      records_of(std::string_view(file).substr(8, summary_start - 8), 8);
  if (data.empty() || data.front().op != 0x01 || data.back().op != 0x0F) {
    ADD_FAILURE() << "the data section must start with a Header and end with Data End";
    return out;
  }
  {
    Fields h(data.front().content);
    out.profile = h.string();
    out.library = h.string();
  }
  Fields data_end(data.back().content);
  EXPECT_EQ(data_end.get<std::uint32_t>(),
            crc32_reference(std::string_view(file).substr(0, data.back().offset)));

  std::map<std::uint64_t, Record> chunks;  // by offset
  std::map<std::uint64_t, Record> metadata_records;
  for (std::size_t i = 1; i + 1 < data.size(); ++i) {
    const Record& r = data[i];
    Fields f(r.content);
    if (r.op == 0x03) {
      ReadSchema s;
      s.id = f.get<std::uint16_t>();
      s.name = f.string();
      s.encoding = f.string();
      s.data = f.string();
      EXPECT_NE(s.id, 0);
      out.schemas[s.id] = s;
    } else if (r.op == 0x04) {
      ReadChannel c;
      c.id = f.get<std::uint16_t>();
      c.schema_id = f.get<std::uint16_t>();
      c.topic = f.string();
      c.encoding = f.string();
      (void)f.string_map();
      EXPECT_TRUE(c.schema_id == 0 || out.schemas.count(c.schema_id)) << c.topic;
      out.channels[c.id] = c;
    } else if (r.op == 0x0C) {
      const std::string name = f.string();
      out.metadata[name] = f.string_map();
      metadata_records[r.offset] = r;
    } else if (r.op == 0x06) {
      chunks[r.offset] = r;
      ++out.chunk_count;
      const auto start = f.get<std::uint64_t>();
      const auto end = f.get<std::uint64_t>();
      const auto size = f.get<std::uint64_t>();
      const auto crc = f.get<std::uint32_t>();
      const std::string compression = f.string();
      const std::string_view compressed = f.bytes(f.get<std::uint64_t>());
      std::string records;
      if (compression == "zstd") {
        records.resize(size);
        const std::size_t n =
            ZSTD_decompress(records.data(), records.size(), compressed.data(), compressed.size());
        EXPECT_EQ(n, size) << "zstd: " << ZSTD_getErrorName(n);
      } else {
        EXPECT_EQ(compression, "");
        records = std::string(compressed);
      }
      EXPECT_EQ(crc, crc32_reference(records));
      // The message indexes right after the chunk: one per channel in it, pointing at the
      // messages with their log times.
      std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> expected;
      std::uint64_t first = UINT64_MAX, last = 0;
      for (const Record& m : records_of(records)) {
        EXPECT_EQ(m.op, 0x05) << "only messages in krhr's chunks";
        ReadMessage message = parse_message(m.content);
        EXPECT_TRUE(out.channels.count(message.channel_id)) << "message before its channel";
        expected[message.channel_id].emplace_back(message.log_time, m.offset);
        first = std::min(first, message.log_time);
        last = std::max(last, message.log_time);
        out.messages.push_back(std::move(message));
      }
      EXPECT_EQ(start, first);
      EXPECT_EQ(end, last);
      std::size_t k = i + 1;
      for (const auto& [channel, entries] : expected) {
        if (k >= data.size() || data[k].op != 0x07) {
          ADD_FAILURE() << "missing message index of channel " << channel;
          break;
        }
        Fields mi(data[k].content);
        EXPECT_EQ(mi.get<std::uint16_t>(), channel);
        Fields list(mi.bytes(mi.get<std::uint32_t>()));
        std::vector<std::pair<std::uint64_t, std::uint64_t>> got;
        while (!list.done()) {
          const auto t = list.get<std::uint64_t>();
          got.emplace_back(t, list.get<std::uint64_t>());
        }
        EXPECT_EQ(got, entries) << "message index of channel " << channel;
        ++k;
      }
    }
  }

  // The summary: groups by opcode, each pointed at by a Summary Offset.
  const std::vector<Record> summary =
      records_of(std::string_view(file).substr(summary_start, summary_offset_start - summary_start),
                 summary_start);
  std::map<std::uint8_t, std::pair<std::uint64_t, std::uint64_t>> groups;
  for (const Record& r : summary) {
    auto& g = groups[r.op];
    if (g.second == 0) g.first = r.offset;
    EXPECT_EQ(g.first + g.second, r.offset)
        << "summary records of opcode " << int(r.op) << " are not grouped";
    g.second += r.length;
  }
  const std::vector<Record> offsets = records_of(
      std::string_view(file).substr(summary_offset_start, footer_at - summary_offset_start),
      summary_offset_start);
  EXPECT_EQ(offsets.size(), groups.size());
  for (const Record& r : offsets) {
    EXPECT_EQ(r.op, 0x0E);
    Fields f(r.content);
    const auto op = f.get<std::uint8_t>();
    const auto start = f.get<std::uint64_t>();
    const auto length = f.get<std::uint64_t>();
    EXPECT_EQ(groups[op], std::make_pair(start, length)) << "summary offset of opcode " << int(op);
  }
  std::uint64_t indexed_chunks = 0;
  for (const Record& r : summary) {
    Fields f(r.content);
    if (r.op == 0x08) {
      ++indexed_chunks;
      const auto start = f.get<std::uint64_t>();
      const auto end = f.get<std::uint64_t>();
      const auto offset = f.get<std::uint64_t>();
      const auto length = f.get<std::uint64_t>();
      const auto index_offsets = f.u16_u64_map();
      const auto index_length = f.get<std::uint64_t>();
      (void)start;
      (void)end;
      const auto chunk = chunks.find(offset);
      if (chunk == chunks.end()) {
        ADD_FAILURE() << "chunk index points at no chunk (" << offset << ")";
        continue;
      }
      EXPECT_EQ(chunk->second.length, length);
      std::uint64_t at = offset + length;
      for (const auto& [channel, index_at] : index_offsets) {
        EXPECT_EQ(index_at, at) << "message index of channel " << channel;
        Fields mi(std::string_view(file).substr(index_at));
        EXPECT_EQ(mi.get<std::uint8_t>(), 0x07);
        at += 9 + mi.get<std::uint64_t>();
      }
      EXPECT_EQ(at - (offset + length), index_length);
    } else if (r.op == 0x0B) {
      out.statistics_messages = f.get<std::uint64_t>();
      EXPECT_EQ(f.get<std::uint16_t>(), out.schemas.size());
      EXPECT_EQ(f.get<std::uint32_t>(), out.channels.size());
      EXPECT_EQ(f.get<std::uint32_t>(), 0u);
      EXPECT_EQ(f.get<std::uint32_t>(), out.metadata.size());
      EXPECT_EQ(f.get<std::uint32_t>(), out.chunk_count);
      (void)f.get<std::uint64_t>();
      (void)f.get<std::uint64_t>();
      out.statistics_channel_counts = f.u16_u64_map();
    } else if (r.op == 0x0D) {
      const auto offset = f.get<std::uint64_t>();
      const auto length = f.get<std::uint64_t>();
      const std::string name = f.string();
      const auto m = metadata_records.find(offset);
      EXPECT_TRUE(m != metadata_records.end() && m->second.length == length) << name;
    }
  }
  EXPECT_EQ(indexed_chunks, out.chunk_count);
  EXPECT_EQ(out.statistics_messages, out.messages.size());
  return out;
}

}  // namespace krhr::mcap::test

// The MCAP writer's files, read back by the test reader (its own parsing and CRC): structure,
// chunks and their CRCs, message indexes, summary, summary offsets, statistics, metadata.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "server/export/mcap/writer.hpp"
#include "tests/export/mcap_test_reader.hpp"

namespace krhr::mcap {
namespace {

std::string payload(int k) {
  return "{\"k\":" + std::to_string(k) + ",\"pad\":\"" +
         std::string(static_cast<std::size_t>(k % 7), 'x') + "\"}";
}

TEST(McapWriter, AnEmptyFileIsValid) {
  Writer w({.profile = "", .library = "test", .chunk_bytes = 1024, .zstd_level = 3});
  w.finish();
  const std::string file = w.take_output();
  const test::ReadFile r = test::read_and_check(file);
  EXPECT_EQ(r.library, "test");
  EXPECT_EQ(r.messages.size(), 0u);
  EXPECT_EQ(r.chunk_count, 0u);
  EXPECT_EQ(w.bytes_written(), file.size());
}

class McapWriterChunks : public ::testing::TestWithParam<int> {};  // zstd level, 0 = none

TEST_P(McapWriterChunks, MessagesComeBackFromEveryChunkWithTheirIndexes) {
  Writer w({.profile = "x-test", .library = "test", .chunk_bytes = 500, .zstd_level = GetParam()});
  const auto schema = w.add_schema("s", "jsonschema", "{\"type\":\"object\"}");
  const auto a = w.add_channel(schema, "/a", "json");
  const auto b = w.add_channel(schema, "/b", "json", {{"unit", "m"}});
  const auto none = w.add_channel(0, "/none", "json");
  w.add_metadata("notes", {{"text", "hello"}});
  std::string file = w.take_output();  // streamed in pieces
  constexpr int kMessages = 300;
  for (int k = 0; k < kMessages; ++k) {
    // Log times not monotonic across channels: the writer must not assume they are.
    const auto channel = k % 3 == 0 ? b : a;
    const std::uint64_t t = 1'000'000'000ull * 1700000000 + 1000ull * k + (k % 3 == 0 ? 7 : 0);
    w.add_message(channel, static_cast<std::uint32_t>(k), t, t + 1, payload(k));
    if (k % 50 == 0) file += w.take_output();
  }
  w.add_metadata("late", {{"a", "b"}});  // closes the open chunk first
  w.finish();
  file += w.take_output();
  EXPECT_EQ(w.bytes_written(), file.size());

  const test::ReadFile r = test::read_and_check(file);
  EXPECT_EQ(r.profile, "x-test");
  ASSERT_EQ(r.messages.size(), static_cast<std::size_t>(kMessages));
  EXPECT_GT(r.chunk_count, 10u) << "500-byte chunks";
  for (int k = 0; k < kMessages; ++k) {
    const test::ReadMessage& m = r.messages[static_cast<std::size_t>(k)];
    EXPECT_EQ(m.channel_id, k % 3 == 0 ? b : a);
    EXPECT_EQ(m.sequence, static_cast<std::uint32_t>(k));
    EXPECT_EQ(m.publish_time, m.log_time + 1);
    EXPECT_EQ(m.data, payload(k));
  }
  EXPECT_EQ(r.statistics_channel_counts.at(a), 200u);
  EXPECT_EQ(r.statistics_channel_counts.at(b), 100u);
  EXPECT_EQ(r.statistics_channel_counts.at(none), 0u);
  EXPECT_EQ(r.metadata.at("notes").at("text"), "hello");
  EXPECT_EQ(r.metadata.at("late").at("a"), "b");
  EXPECT_EQ(r.channels.at(none).schema_id, 0);
  EXPECT_EQ(w.statistics().message_count, static_cast<std::uint64_t>(kMessages));
}

INSTANTIATE_TEST_SUITE_P(Compression, McapWriterChunks, ::testing::Values(0, 1, 3));

TEST(McapWriter, RefusesWhatTheFormatCannotHold) {
  Writer w(WriterOptions{});
  EXPECT_THROW((void)w.add_channel(1, "/a", "json"), std::invalid_argument);  // no schema 1
  EXPECT_THROW((void)w.add_channel(0, "", "json"), std::invalid_argument);
  const auto c = w.add_channel(0, "/a", "json");
  EXPECT_THROW(w.add_message(static_cast<std::uint16_t>(c + 1), 0, 0, 0, "{}"),
               std::invalid_argument);
  w.finish();
  EXPECT_THROW(w.add_message(c, 0, 0, 0, "{}"), std::logic_error);
  EXPECT_NO_THROW(w.finish());
  WriterOptions too_high;
  too_high.zstd_level = 99;
  EXPECT_THROW(Writer{too_high}, std::invalid_argument);
}

}  // namespace
}  // namespace krhr::mcap

// A full store (issue 13), through SQLite's own size limit (max_page_count): the writer stops
// logging samples, says so (stats, a `logging_stopped` event), counts what it loses, never
// throws, and logs again once retention has made room (`logging_resumed`, with the count).
#include <gtest/gtest.h>

#include <string>

#include "server/store/session_store.hpp"
#include "server/store/session_writer.hpp"
#include "server/store/store_room.hpp"
#include "tests/store/store_test_support.hpp"

namespace krhr::store {
namespace {

std::int64_t stored(SessionStore& store, std::int64_t id) {
  return store.database().query_int("SELECT COUNT(*) FROM samples WHERE session_id = " +
                                    std::to_string(id));
}

TEST(StoreFull, LoggingStopsVisiblyWhenTheDatabaseIsFullAndResumesWhenThereIsRoom) {
  test::TempFolder folder;
  const auto db = folder.file("full.db");
  SessionStore store(db);
  const std::int64_t old = store.begin_session("old", "{}", 1000);
  test::write_session_data(db, old, test::synthetic_samples(8000, 1000));
  store.end_session(old, EndReason::kStopped);
  const auto used = store.used_bytes();
  const std::int64_t id = store.begin_session("v", "{}", 1000);

  rt::SpscRing<rt::Sample> samples(4096);
  rt::SpscRing<rt::Event> events(64);
  const std::uint64_t cap = used + (1 << 20);  // room for about 1 MiB more
  SessionWriter writer(db, id, samples, events,
                       {.log_hz = 0, .min_free_bytes = 0, .max_db_bytes = cap});
  std::uint64_t seq = 0;
  const auto push = [&](int n) {
    for (int k = 0; k < n; ++k, ++seq)
      ASSERT_TRUE(samples.push(test::synthetic_sample(seq, static_cast<double>(seq) / 1000.0)));
  };
  for (int batch = 0; batch < 1000 && writer.stats().logging; ++batch) {
    push(200);
    (void)writer.write_batch();
  }
  WriterStats s = writer.stats();
  std::printf(
      "[ figures  ] cap %.2f MiB: %llu samples stored, then full after %llu failed "
      "batches: %s\n",
      static_cast<double>(cap) / 1048576.0, static_cast<unsigned long long>(s.samples_written),
      static_cast<unsigned long long>(s.failed_batches), s.stop_reason.c_str());
  ASSERT_FALSE(s.logging) << "the database never filled";
  EXPECT_GT(s.samples_written, 0u) << "batches were stored until the cap was reached";
  EXPECT_GE(s.failed_batches, 1u);
  EXPECT_EQ(s.stops, 1u);
  EXPECT_NE(s.stop_reason.find("full"), std::string::npos) << s.stop_reason;
  EXPECT_NE(s.last_error.find("full"), std::string::npos) << s.last_error;
  EXPECT_GT(s.samples_lost, 0u);
  EXPECT_EQ(static_cast<std::uint64_t>(stored(store, id)), s.samples_written);
  EXPECT_LE(store.database().query_int("PRAGMA page_count") *
                store.database().query_int("PRAGMA page_size"),
            static_cast<std::int64_t>(cap));

  // While full: every further sample is counted lost, nothing else breaks.
  const std::uint64_t lost_before = s.samples_lost;
  const std::int64_t stored_before = stored(store, id);
  for (int i = 0; i < 3; ++i) {
    push(1000);
    EXPECT_NO_THROW((void)writer.write_batch());
  }
  s = writer.stats();
  EXPECT_EQ(s.samples_lost, lost_before + 3000);
  EXPECT_EQ(stored(store, id), stored_before);

  // Retention deletes the old session: its pages are free again, logging resumes.
  RetentionPolicy policy;
  policy.min_room_bytes = 4 << 20;
  policy.max_db_bytes = cap;
  const RetentionResult r = store.apply_retention(policy);
  ASSERT_EQ(r.deleted_sessions.size(), 1u);
  EXPECT_EQ(r.deleted_sessions[0], old);
  EXPECT_GE(store_room_bytes(store.database(), cap), kResumeMarginBytes);
  push(500);
  EXPECT_EQ(writer.write_batch(), 500u) << "logging did not resume";
  s = writer.stats();
  EXPECT_TRUE(s.logging);
  EXPECT_EQ(stored(store, id), stored_before + 500);
  writer.stop();

  // The session's events tell the story: stopped (why), resumed (how many were lost).
  const auto list = store.events(id);
  const EventRecord* stopped = nullptr;
  const EventRecord* resumed = nullptr;
  for (const EventRecord& e : list) {
    if (e.kind == "data_gap" && e.name == "logging_stopped") stopped = &e;
    if (e.kind == "data_gap" && e.name == "logging_resumed") resumed = &e;
  }
  ASSERT_NE(stopped, nullptr);
  EXPECT_NE(stopped->text.find("full"), std::string::npos) << stopped->text;
  ASSERT_NE(resumed, nullptr);
  EXPECT_EQ(static_cast<std::uint64_t>(resumed->detail), s.samples_lost);
  EXPECT_EQ(store.database().query_text("PRAGMA integrity_check"), "ok");
}

TEST(StoreFull, BelowTheFreeSpaceWatermarkLoggingStopsBeforeTheDiskIsFull) {
  test::TempFolder folder;
  SessionStore store(folder.file("watermark.db"));
  const std::int64_t id = store.begin_session("v", "{}", 1000);
  rt::SpscRing<rt::Sample> samples(4096);
  rt::SpscRing<rt::Event> events(64);
  // A watermark no disk clears: 1 EiB.
  SessionWriter writer(store.path(), id, samples, events,
                       {.log_hz = 0, .min_free_bytes = 1ULL << 60});
  for (std::uint64_t k = 0; k < 1000; ++k)
    ASSERT_TRUE(samples.push(test::synthetic_sample(k, 0.001 * k)));
  EXPECT_EQ(writer.write_batch(), 0u);
  const WriterStats s = writer.stats();
  EXPECT_FALSE(s.logging);
  EXPECT_NE(s.stop_reason.find("watermark"), std::string::npos) << s.stop_reason;
  EXPECT_EQ(s.samples_lost, 1000u);
  EXPECT_EQ(s.failed_batches, 0u) << "nothing was even tried";
  writer.stop();
  EXPECT_EQ(stored(store, id), 0);
  bool told = false;
  for (const EventRecord& e : store.events(id))
    told = told || e.name == "logging_stopped";
  EXPECT_TRUE(told) << "the event is written: there is room for it";
}

}  // namespace
}  // namespace krhr::store

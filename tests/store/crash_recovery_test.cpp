// Crash safety, in-process variant: the files are copied as a killed process would leave
// them (committed batches, plus uncommitted frames spilled into the WAL), then reopened.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "server/store/database.hpp"
#include "server/store/session_store.hpp"
#include "server/store/session_writer.hpp"
#include "server/store/transaction.hpp"
#include "tests/store/store_test_support.hpp"

namespace krhr::store {
namespace {

std::string bytes_of(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void copy_as_left_by_a_crash(const std::filesystem::path& from, const std::filesystem::path& to) {
  std::filesystem::copy_file(from, to);
  // The -shm index is rebuilt from the WAL on open, as after a reboot.
  std::filesystem::copy_file(from.string() + "-wal", to.string() + "-wal");
}

TEST(CrashRecovery, ASessionLeftOpenIsClosedAsCrashedWithItsCommittedData) {
  test::TempFolder folder;
  const auto live = folder.file("live.db");
  const auto crashed = folder.file("crashed.db");

  SessionStore store(live);
  const std::int64_t id = store.begin_session("test", "{}", 1000);
  rt::SpscRing<rt::Sample> samples(2048);
  rt::SpscRing<rt::Event> events(16);
  SessionWriter writer(live, id, samples, events, {.log_hz = 0});
  for (std::uint64_t k = 0; k < 1000; ++k) {
    ASSERT_TRUE(samples.push(test::synthetic_sample(k, 0.001 * static_cast<double>(k))));
  }
  ASSERT_EQ(writer.write_batch(), 1000u);

  // A batch in flight: its pages reach the WAL, its commit never does.
  Database in_flight(live);
  in_flight.exec("PRAGMA cache_size = 1");
  const std::string wal_before = bytes_of(live.string() + "-wal");
  Transaction uncommitted(in_flight);
  in_flight.exec("INSERT INTO samples SELECT * FROM samples");
  in_flight.exec("INSERT INTO samples SELECT * FROM samples");
  ASSERT_NE(bytes_of(live.string() + "-wal"), wal_before)
      << "the uncommitted batch did not spill into the WAL; the test proves less than it says";

  copy_as_left_by_a_crash(live, crashed);

  SessionStore reopened(crashed);
  EXPECT_EQ(reopened.database().query_text("PRAGMA integrity_check"), "ok");
  const std::int64_t next = reopened.begin_session("test", "{}", 1000);
  EXPECT_NE(next, id);
  const SessionDetails old = reopened.session(id);
  EXPECT_EQ(old.end_reason, EndReason::kCrashed);
  ASSERT_TRUE(old.ended_at.has_value());
  EXPECT_NEAR(old.duration_s, 0.999, 0.0011);  // its last sample, to the millisecond
  EXPECT_EQ(old.sample_count, 1000);
  EXPECT_EQ(reopened.database().query_int("SELECT COUNT(*) FROM samples WHERE session_id = " +
                                          std::to_string(id)),
            1000);
  const auto series = reopened.samples(id, 0.0, 1.0, std::vector<std::string>{"p"}, 0);
  ASSERT_EQ(series.t.size(), 1000u);
  EXPECT_EQ(series.columns[0].values[500],
            sample_values(test::synthetic_sample(500, 0.5))[27]);  // p_x
  EXPECT_FALSE(reopened.session(next).end_reason.has_value());
}

TEST(CrashRecovery, ACrashedSessionWithoutSamplesEndsAtItsStart) {
  test::TempFolder folder;
  const auto file = folder.file("empty.db");
  std::int64_t id = 0;
  {
    SessionStore store(file);
    id = store.begin_session("test", "{}", 1000);
  }  // never ended
  SessionStore store(file);
  store.begin_session("test", "{}", 1000);
  const SessionDetails old = store.session(id);
  EXPECT_EQ(old.end_reason, EndReason::kCrashed);
  EXPECT_EQ(old.duration_s, 0.0);
}

TEST(CrashRecovery, SessionsThatEndedNormallyKeepTheirEndReason) {
  test::TempFolder folder;
  SessionStore store(folder.file("normal.db"));
  const std::int64_t stopped = store.begin_session("test", "{}", 1000);
  store.end_session(stopped, EndReason::kStopped);
  const std::int64_t faulted = store.begin_session("test", "{}", 1000);
  store.end_session(faulted, EndReason::kFaultExit);
  EXPECT_EQ(store.close_crashed_sessions(), 0);
  store.begin_session("test", "{}", 1000);
  EXPECT_EQ(store.session(stopped).end_reason, EndReason::kStopped);
  EXPECT_EQ(store.session(faulted).end_reason, EndReason::kFaultExit);
}

}  // namespace
}  // namespace krhr::store

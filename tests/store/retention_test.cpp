#include <gtest/gtest.h>

#include <chrono>

#include "server/store/session_store.hpp"
#include "server/store/store_error.hpp"
#include "tests/store/store_test_support.hpp"

namespace krhr::store {
namespace {

using std::chrono::hours;

class RetentionTest : public ::testing::Test {
 protected:
  // Four ended sessions (oldest first) and a running one, each with 2 s of samples.
  RetentionTest() : store_(folder_.file("retention.db")) {
    for (int i = 0; i < 5; ++i) {
      const std::uint64_t before = store_.used_bytes();
      const std::int64_t id = store_.begin_session("v", "{}", 1000);
      test::write_session_data(store_.path(), id, test::synthetic_samples(2000, 1000));
      session_bytes_ = store_.used_bytes() - before;
      if (i < 4) store_.end_session(id, EndReason::kStopped);
      ids_.push_back(id);
    }
  }

  bool exists(std::int64_t id) {
    return store_.database().query_int("SELECT COUNT(*) FROM sessions WHERE id = " +
                                       std::to_string(id)) == 1;
  }

  test::TempFolder folder_;
  SessionStore store_;
  std::vector<std::int64_t> ids_;
  std::uint64_t session_bytes_ = 0;
};

TEST_F(RetentionTest, ASizeLimitRemovesTheOldestWholeSessionsFirst) {
  ASSERT_GT(session_bytes_, 500'000u);
  const std::uint64_t total = store_.used_bytes();
  const RetentionResult result =
      store_.apply_retention({.max_total_bytes = total - session_bytes_ - session_bytes_ / 2});
  EXPECT_EQ(result.deleted_sessions, (std::vector<std::int64_t>{ids_[0], ids_[1]}));
  EXPECT_EQ(result.bytes_before, total);
  EXPECT_LE(result.bytes_after, total - session_bytes_ - session_bytes_ / 2);
  for (std::size_t i = 2; i < ids_.size(); ++i)
    EXPECT_TRUE(exists(ids_[i])) << ids_[i];
  // Whole sessions: nothing of the deleted ones is left, all of the others is.
  EXPECT_EQ(store_.database().query_int("SELECT COUNT(*) FROM samples"), 3 * 2000);
}

TEST_F(RetentionTest, TheRunningSessionIsNeverRemovedEvenAboveTheLimit) {
  const RetentionResult result = store_.apply_retention({.max_total_bytes = 1});
  EXPECT_EQ(result.deleted_sessions,
            (std::vector<std::int64_t>{ids_[0], ids_[1], ids_[2], ids_[3]}));
  EXPECT_TRUE(exists(ids_[4]));
  EXPECT_EQ(store_.session(ids_[4]).sample_count, 2000);
}

TEST_F(RetentionTest, AnAgeLimitRemovesSessionsThatEndedBeforeIt) {
  store_.database().exec(
      "UPDATE sessions SET started_at = '2020-01-01T00:00:00.000Z',"
      " ended_at = '2020-01-01T01:00:00.000Z' WHERE id IN (" +
      std::to_string(ids_[0]) + ", " + std::to_string(ids_[1]) + ")");
  EXPECT_EQ(store_.apply_retention({.max_age_days = 30}).deleted_sessions,
            (std::vector<std::int64_t>{ids_[0], ids_[1]}));
  const auto now = std::chrono::system_clock::now();
  EXPECT_TRUE(
      store_.apply_retention({.max_age_days = 1}, now + hours(23)).deleted_sessions.empty());
  EXPECT_EQ(store_.apply_retention({.max_age_days = 1}, now + hours(25)).deleted_sessions,
            (std::vector<std::int64_t>{ids_[2], ids_[3]}));
  EXPECT_TRUE(exists(ids_[4]));
}

TEST_F(RetentionTest, NoLimitsRemoveNothing) {
  EXPECT_TRUE(store_.apply_retention({}).deleted_sessions.empty());
  EXPECT_THROW(store_.apply_retention({.max_age_days = -1}), BadRequestError);
}

TEST_F(RetentionTest, FreedSpaceIsReusedByNewSamples) {
  store_.apply_retention({.max_total_bytes = 1});
  const auto file_size = std::filesystem::file_size(store_.path());
  store_.end_session(ids_[4], EndReason::kStopped);
  const std::int64_t id = store_.begin_session("v", "{}", 1000);
  test::write_session_data(store_.path(), id, test::synthetic_samples(2000, 1000));
  EXPECT_LE(std::filesystem::file_size(store_.path()), file_size);
}

}  // namespace
}  // namespace krhr::store

#include "server/store/session_store.hpp"

#include <gtest/gtest.h>

#include "server/store/store_error.hpp"
#include "tests/store/store_test_support.hpp"

namespace krhr::store {
namespace {

class SessionStoreTest : public ::testing::Test {
 protected:
  SessionStoreTest() : store_(folder_.file("sessions.db")) {}

  std::int64_t rows(const std::string& table, std::int64_t session_id) {
    return store_.database().query_int("SELECT COUNT(*) FROM " + table +
                                       " WHERE session_id = " + std::to_string(session_id));
  }

  test::TempFolder folder_;
  SessionStore store_;
};

rt::Event fault_at(double t_s) {
  rt::Event e;
  e.t_s = t_s;
  e.kind = rt::EventKind::kFault;
  e.code = 3;
  return e;
}

TEST_F(SessionStoreTest, BeginSessionRecordsWhatRan) {
  const std::int64_t id = store_.begin_session("1.2.3", R"({"rate_hz": 1000})", 1000);
  const SessionDetails s = store_.session(id);
  EXPECT_EQ(s.software_version, "1.2.3");
  EXPECT_EQ(s.config_json, R"({"rate_hz": 1000})");
  EXPECT_EQ(s.sample_rate_hz, 1000.0);
  EXPECT_FALSE(s.end_reason.has_value());
  EXPECT_FALSE(s.ended_at.has_value());
  EXPECT_FALSE(s.host.empty());
  // ISO-8601 UTC with milliseconds.
  ASSERT_EQ(s.started_at.size(), 24u) << s.started_at;
  EXPECT_EQ(s.started_at[10], 'T');
  EXPECT_EQ(s.started_at.back(), 'Z');
}

TEST_F(SessionStoreTest, EndSessionSetsTheReasonOnce) {
  const std::int64_t id = store_.begin_session("v", "{}", 500);
  store_.end_session(id, EndReason::kFaultExit);
  const SessionDetails s = store_.session(id);
  EXPECT_EQ(s.end_reason, EndReason::kFaultExit);
  ASSERT_TRUE(s.ended_at.has_value());
  EXPECT_GE(*s.ended_at, s.started_at);
  EXPECT_THROW(store_.end_session(id, EndReason::kStopped), ConflictError);
  EXPECT_THROW(store_.end_session(id + 1, EndReason::kStopped), NotFoundError);
}

TEST_F(SessionStoreTest, ASecondSessionCannotBeginWhileOneRuns) {
  const std::int64_t id = store_.begin_session("v", "{}", 1000);
  EXPECT_THROW(store_.begin_session("v", "{}", 1000), ConflictError);
  store_.end_session(id, EndReason::kStopped);
  const std::int64_t next = store_.begin_session("v", "{}", 1000);
  EXPECT_GT(next, id);
  SessionStore other(store_.path());
  other.end_session(next, EndReason::kStopped);
  EXPECT_GT(store_.begin_session("v", "{}", 1000), next) << "ended elsewhere, still refused";
}

TEST_F(SessionStoreTest, ASampleRateThatIsNotPositiveIsRefused) {
  EXPECT_THROW(store_.begin_session("v", "{}", 0), BadRequestError);
  EXPECT_THROW(store_.begin_session("v", "{}", std::nan("")), BadRequestError);
}

TEST_F(SessionStoreTest, NotesAreReplaced) {
  const std::int64_t id = store_.begin_session("v", "{}", 1000);
  store_.set_notes(id, "first try");
  store_.set_notes(id, "gripper slipped at 12 s");
  EXPECT_EQ(store_.session(id).notes, "gripper slipped at 12 s");
  EXPECT_THROW(store_.set_notes(id + 1, "x"), NotFoundError);
}

TEST_F(SessionStoreTest, DeletingASessionRemovesAllItsData) {
  const std::int64_t id = store_.begin_session("v", "{}", 1000);
  {
    rt::SpscRing<rt::Sample> samples(64);
    rt::SpscRing<rt::Event> events(8);
    (void)events.push(fault_at(0.01));
    for (const auto& s : test::synthetic_samples(50, 1000))
      (void)samples.push(s);
    SessionWriter writer(store_.path(), id, samples, events, {.log_hz = 0});
    writer.submit(ParamChange{0.02, "x", 1, 2, "m", Role::kOperator});
    writer.submit(BlackBox{0.01, 3, "fault", test::synthetic_samples(20, 1000)});
    writer.stop();
  }
  EXPECT_THROW(store_.delete_session(id), ConflictError) << "the running session was deleted";
  store_.end_session(id, EndReason::kStopped);
  const std::int64_t kept = store_.begin_session("v", "{}", 1000);
  test::write_session_data(store_.path(), kept, test::synthetic_samples(10, 1000));

  store_.delete_session(id);
  EXPECT_THROW((void)store_.session(id), NotFoundError);
  for (const char* table : {"samples", "events", "param_changes", "black_boxes"}) {
    EXPECT_EQ(rows(table, id), 0) << table;
  }
  EXPECT_EQ(store_.database().query_int("SELECT COUNT(*) FROM black_box_samples"), 0);
  EXPECT_EQ(rows("samples", kept), 10);
  EXPECT_THROW(store_.delete_session(id), NotFoundError);
}

TEST_F(SessionStoreTest, ListSessionsPagesNewestFirstWithCounts) {
  std::vector<std::int64_t> ids;
  for (int i = 0; i < 5; ++i) {
    const std::int64_t id = store_.begin_session("v", "{}", 1000);
    std::vector<rt::Event> faults(static_cast<std::size_t>(i));
    for (int f = 0; f < i; ++f)
      faults[static_cast<std::size_t>(f)] = fault_at(0.001 * f);
    const auto n = static_cast<std::size_t>(10 * (i + 1));
    test::write_session_data(store_.path(), id, test::synthetic_samples(n, 1000), faults);
    if (i < 4) store_.end_session(id, EndReason::kStopped);
    ids.push_back(id);
  }
  const SessionPage first = store_.list_sessions(1, 2);
  EXPECT_EQ(first.total, 5);
  ASSERT_EQ(first.sessions.size(), 2u);
  EXPECT_EQ(first.sessions[0].id, ids[4]);
  EXPECT_EQ(first.sessions[0].sample_count, 50);
  EXPECT_EQ(first.sessions[0].fault_count, 4);
  EXPECT_FALSE(first.sessions[0].end_reason.has_value());
  EXPECT_DOUBLE_EQ(first.sessions[0].duration_s, 0.049);  // running: its last sample
  EXPECT_EQ(first.sessions[1].id, ids[3]);
  EXPECT_EQ(first.sessions[1].end_reason, EndReason::kStopped);
  const SessionPage last = store_.list_sessions(3, 2);
  ASSERT_EQ(last.sessions.size(), 1u);
  EXPECT_EQ(last.sessions[0].id, ids[0]);
  EXPECT_EQ(last.sessions[0].fault_count, 0);
  EXPECT_TRUE(store_.list_sessions(4, 2).sessions.empty());
  EXPECT_THROW((void)store_.list_sessions(0, 2), BadRequestError);
  EXPECT_THROW((void)store_.list_sessions(1, 0), BadRequestError);
  EXPECT_THROW((void)store_.list_sessions(1, 1001), BadRequestError);
}

TEST_F(SessionStoreTest, AnUnknownSessionIsNotFoundEverywhere) {
  EXPECT_THROW((void)store_.session(42), NotFoundError);
  EXPECT_THROW((void)store_.events(42), NotFoundError);
  EXPECT_THROW((void)store_.param_changes(42), NotFoundError);
  EXPECT_THROW((void)store_.black_boxes(42), NotFoundError);
  EXPECT_THROW((void)store_.black_box_samples(42), NotFoundError);
}

}  // namespace
}  // namespace krhr::store

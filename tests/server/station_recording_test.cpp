// The krhr binary as a child process recording its sessions: a 5 s run at 250 Hz, a kill -9
// in the middle of a session, and retention at start-up. The station runs in real time here,
// so every count is judged against what the loop executed (see SampleWindow).

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "server/store/sample_columns.hpp"
#include "server/store/session_store.hpp"
#include "server/store/statement.hpp"
#include "tests/app/cli_test_support.hpp"
#include "tests/app/krhr_child.hpp"
#include "tests/server/ws_test_client.hpp"
#include "tests/store/store_test_support.hpp"

namespace krhr::test {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;
constexpr const char* kToken = "recording-test-token-0123456789";
constexpr double kControlHz = 1000;  // config/robot.json: drives.rate_hz
constexpr double kLogHz = 250;

using Child = app::test::KrhrChild;

std::vector<std::string> station_args(const std::filesystem::path& db, double duration_s,
                                      std::vector<std::string> more = {}) {
  std::vector<std::string> args = {
      "--sim",   "--port",     "0",
      "--db",    db.string(),  "--log-hz",
      "250",     "--duration", std::to_string(duration_s),
      "--token", kToken,       "--print-hz",
      "0",       "--config",   std::string(KRHR_SOURCE_DIR) + "/config/robot.json"};
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

// The port in "krhr: operator station at http://127.0.0.1:PORT/ ...".
unsigned short port_of(const std::string& out) {
  const std::string url = "operator station at http://127.0.0.1:";
  const auto at = out.find(url);
  if (at == std::string::npos) return 0;
  return static_cast<unsigned short>(std::strtoul(out.c_str() + at + url.size(), nullptr, 10));
}

// The stored samples of a session in [first_t, first_t + span_s), and what the loop executed
// meanwhile. Session time follows the cycle deadlines, so a period the loop skipped (a host
// stall) is a gap in time that no sample can fill, while `seq` counts executed cycles:
// `stalled_s` is the time of the window in which the loop did not run, the window's length
// less the periods of the cycles executed in it (up to the first sample after it, if any).
struct SampleWindow {
  std::int64_t count = 0;
  double first_t = 0, last_t = 0;
  double stalled_s = 0;
  // Samples at kLogHz over a span, less those the stalls made impossible.
  [[nodiscard]] double expected(double span_s) const {
    return (span_s - std::max(0.0, stalled_s)) * kLogHz;
  }
};

SampleWindow sample_window(store::Database& db, std::int64_t session, double span_s) {
  SampleWindow w;
  store::Statement rows(db, "SELECT t, seq FROM samples WHERE session_id = ? ORDER BY t, rowid");
  rows.bind(1, session);
  bool first = true;
  std::int64_t first_seq = 0, last_seq = 0;
  std::optional<std::int64_t> seq_after;
  while (rows.step()) {
    const double t = rows.column_double(0);
    if (first) {
      w.first_t = t;
      first_seq = rows.column_int64(1);
      first = false;
    }
    if (t >= w.first_t + span_s) {
      seq_after = rows.column_int64(1);
      break;
    }
    ++w.count;
    w.last_t = t;
    last_seq = rows.column_int64(1);
  }
  w.stalled_s =
      seq_after ? span_s - static_cast<double>(*seq_after - first_seq) / kControlHz
                : (w.last_t - w.first_t) - static_cast<double>(last_seq - first_seq) / kControlHz;
  return w;
}

std::vector<std::string> schema_of(store::Database& db) {
  std::vector<std::string> rows;
  store::Statement q(db,
                     "SELECT type || ' ' || name || ' ' || tbl_name || ': ' || COALESCE(sql, '')"
                     " FROM sqlite_master WHERE name NOT LIKE 'sqlite_%' ORDER BY type, name");
  while (q.step())
    rows.push_back(q.column_text(0));
  rows.push_back("user_version " + std::to_string(db.query_int("PRAGMA user_version")));
  return rows;
}

const store::EventRecord* find_event(const std::vector<store::EventRecord>& events,
                                     const std::string& kind, const std::string& name) {
  for (const auto& e : events) {
    if (e.kind == kind && e.name == name) return &e;
  }
  return nullptr;
}

TEST(StationRecording, HelpListsTheRetentionOptions) {
  const auto r = app::test::run_krhr("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--retention-max-mb N"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--retention-days N"), std::string::npos) << r.out;
  for (const char* option : {"--retention-interval-s N", "--store-min-free-mb", "--db-max-mb N"})
    EXPECT_NE(r.out.find(option), std::string::npos) << option << "\n" << r.out;
  const auto bad = app::test::run_krhr("--retention-days soon");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--retention-days needs a number"), std::string::npos) << bad.err;
}

TEST(StationRecording, FiveSecondsAt250HzAreStoredWithTheirColumnsAndEvents) {
  store::test::TempFolder folder;
  const auto db = folder.file("run.db");
  Child child(station_args(db, 5), folder.path(), "run");
  ASSERT_TRUE(child.spawned());
  ASSERT_TRUE(child.wait_for_output("operator station at", std::chrono::seconds(60)))
      << child.out() << child.err();
  const unsigned short port = port_of(child.out());
  ASSERT_NE(port, 0) << child.out();
  {
    // An operator connects (a lease event), changes a parameter, and leaves.
    WsClient ws(port);
    ASSERT_EQ(ws.connect(std::string("/ws?token=") + kToken), 101);
    const auto hello = ws.read_type("hello");
    ASSERT_TRUE(hello);
    EXPECT_EQ((*hello)["role"], "operator");
    const auto ack = ws.command(1, "set_param", {{"name", "guide_damping_linear"}, {"value", 7}});
    ASSERT_TRUE(ack);
    EXPECT_EQ((*ack)["type"], "ack") << ack->dump();
  }
  const auto exit_code = child.wait(std::chrono::seconds(60));
  ASSERT_TRUE(exit_code) << "still running after --duration 5";
  ASSERT_EQ(*exit_code, 0) << child.err();

  store::SessionStore store(db);
  const store::SessionPage page = store.list_sessions(1, 10);
  ASSERT_EQ(page.total, 1);
  const std::int64_t id = page.sessions[0].id;
  const store::SessionDetails d = store.session(id);
  EXPECT_EQ(d.end_reason, store::EndReason::kStopped);
  EXPECT_EQ(d.sample_rate_hz, kControlHz);
  EXPECT_EQ(d.log_hz, kLogHz);

  const SampleWindow w = sample_window(store.database(), id, 5.0);
  std::printf(
      "[ figures  ] 5 s at 250 Hz: %lld samples in [%.3f, %.3f + 5) s (whole session %lld "
      "samples, %.3f s); loop stalled %.3f s of the 5 s -> expected %.1f\n",
      static_cast<long long>(w.count), w.first_t, w.first_t, static_cast<long long>(d.sample_count),
      d.duration_s, w.stalled_s, w.expected(5.0));
  EXPECT_EQ(w.first_t, 0.0) << "the first cycle is logged";
  EXPECT_GE(static_cast<double>(w.count), 0.98 * w.expected(5.0));
  EXPECT_LE(static_cast<double>(w.count), 1.02 * 1250);
  EXPECT_GE(d.sample_count, w.count) << "the run lasted at least --duration";

  // The columns of the table, and values that make sense.
  std::vector<std::string> columns;
  store::Statement info(store.database(), "SELECT name FROM pragma_table_info('samples')");
  while (info.step())
    columns.push_back(info.column_text(0));
  std::vector<std::string> expected = {"session_id", "t", "seq", "mode"};
  expected.insert(expected.end(), store::kValueColumns.begin(), store::kValueColumns.end());
  EXPECT_EQ(columns, expected);
  const store::SampleSeries s =
      store.samples(id, 1.0, 4.0, std::vector<std::string>{"q", "mode"}, 0);
  ASSERT_FALSE(s.t.empty());
  for (std::size_t i = 0; i < s.t.size(); ++i) {
    double norm = 0;
    for (std::size_t c = 0; c < 4; ++c)
      norm += s.columns[c].values[i] * s.columns[c].values[i];
    ASSERT_NEAR(norm, 1.0, 1e-9) << "t = " << s.t[i];
    ASSERT_EQ(s.mode[i], "hold") << "t = " << s.t[i];
  }
  EXPECT_EQ(store.database().query_int("SELECT COUNT(*) FROM samples WHERE p_z IS NULL"), 0);

  // The events: the start in hold, the operator's lease and parameter, the stop.
  const auto events = store.events(id);
  for (const auto& e : events) {
    if (e.kind == "drive") continue;  // nine per drive state change
    std::printf("[ event    ] %8.3f %-15s %-16s %-8s %s\n", e.t_s, e.kind.c_str(), e.name.c_str(),
                e.role.c_str(), e.text.c_str());
  }
  const auto* hold = find_event(events, "mode_change", "hold");
  ASSERT_NE(hold, nullptr);
  EXPECT_LT(hold->t_s, 1.0);
  EXPECT_EQ(hold->role, "system");
  const auto* lease = find_event(events, "operator_action", "lease");
  ASSERT_NE(lease, nullptr);
  EXPECT_EQ(lease->role, "operator");
  EXPECT_NE(lease->text.find("operator lease to client"), std::string::npos) << lease->text;
  const auto* left = find_event(events, "operator_action", "lease_released");
  ASSERT_NE(left, nullptr);
  EXPECT_EQ(left->role, "system");
  EXPECT_GE(left->t_s, lease->t_s);
  const auto* param = find_event(events, "param_change", "guide_damping_linear");
  ASSERT_NE(param, nullptr);
  EXPECT_EQ(param->role, "operator");
  EXPECT_EQ(param->new_value, 7.0);
  const auto changes = store.param_changes(id);
  ASSERT_EQ(changes.size(), 1u);
  EXPECT_EQ(changes[0].name, "guide_damping_linear");
  EXPECT_EQ(changes[0].new_value, 7.0);
  EXPECT_EQ(changes[0].role, "operator");
  EXPECT_EQ(find_event(events, "data_gap", "sample ring"), nullptr) << "no sample was lost";

  // The schema is exactly what the migrations make of an empty file.
  store::SessionStore fresh(folder.file("fresh.db"));
  EXPECT_EQ(schema_of(store.database()), schema_of(fresh.database()));
  EXPECT_EQ(store.database().query_text("PRAGMA integrity_check"), "ok");
}

TEST(StationRecording, AKilledStationLeavesACrashedSessionWithAllButTheLastMoments) {
  store::test::TempFolder folder;
  const auto db = folder.file("crash.db");
  double t_at_kill = 0;
  double wall_s = 0;
  {
    Child child(station_args(db, 600), folder.path(), "killed");
    ASSERT_TRUE(child.spawned());
    ASSERT_TRUE(child.wait_for_output("operator station at", std::chrono::seconds(60)))
        << child.out() << child.err();
    const unsigned short port = port_of(child.out());
    ASSERT_NE(port, 0);
    std::this_thread::sleep_for(std::chrono::seconds(3));
    // The session time the loop has reached: every sample up to it was in the ring.
    const auto status = http_request(port, http::verb::get, "/api/status");
    ASSERT_EQ(status.status, 200);
    t_at_kill = status.json()["t"].get<double>();
    wall_s = std::chrono::duration<double>(Clock::now() - child.started()).count();
    child.kill9();
    const auto code = child.wait(std::chrono::seconds(30));
    ASSERT_TRUE(code);
    EXPECT_EQ(*code, -SIGKILL);
  }
  {
    Child again(station_args(db, 1), folder.path(), "restarted");
    const auto code = again.wait(std::chrono::seconds(60));
    ASSERT_TRUE(code);
    ASSERT_EQ(*code, 0) << again.err();
  }
  store::SessionStore store(db);
  EXPECT_EQ(store.database().query_text("PRAGMA integrity_check"), "ok");
  const store::SessionPage page = store.list_sessions(1, 10);
  ASSERT_EQ(page.total, 2);
  const store::SessionSummary& crashed = page.sessions[1];
  const store::SessionSummary& next = page.sessions[0];
  EXPECT_EQ(crashed.end_reason, store::EndReason::kCrashed);
  EXPECT_EQ(next.end_reason, store::EndReason::kStopped);

  const SampleWindow w = sample_window(store.database(), crashed.id, 1e9);
  std::printf(
      "[ figures  ] killed %.2f s after spawn at session time %.3f s; stored %lld samples up to "
      "t = %.3f s (%.0f ms before the kill); loop stalled %.3f s -> expected %.1f\n",
      wall_s, t_at_kill, static_cast<long long>(w.count), w.last_t, 1e3 * (t_at_kill - w.last_t),
      w.stalled_s, w.expected(w.last_t - w.first_t) + 1);
  EXPECT_GE(t_at_kill, 2.5);
  // The writer commits every 100 ms while it runs, not only at the end: what a kill loses is
  // the figure above (tens of ms on an idle machine); the bound only says it was not most of it.
  EXPECT_GE(w.last_t, t_at_kill - 2.0) << "more than the last 2 s were lost";
  EXPECT_EQ(w.first_t, 0.0);
  // No hole before the end: one sample per 4 ms interval wherever the loop ran.
  EXPECT_GE(static_cast<double>(w.count), 0.99 * (w.expected(w.last_t - w.first_t) + 1) - 2);
  EXPECT_NEAR(crashed.duration_s, w.last_t, 0.0011) << "ended at the time of its last sample";
  EXPECT_EQ(crashed.sample_count, w.count);
}

// `n` ended sessions of `samples` samples each, written as the station would.
std::vector<std::int64_t> old_sessions(const std::filesystem::path& db, int n,
                                       std::size_t samples) {
  store::SessionStore store(db);
  std::vector<std::int64_t> ids;
  for (int i = 0; i < n; ++i) {
    const std::int64_t id = store.begin_session("old", "{}", 1000);
    store::test::write_session_data(db, id, store::test::synthetic_samples(samples, 1000));
    store.end_session(id, store::EndReason::kStopped);
    ids.push_back(id);
  }
  return ids;
}

TEST(StationRecording, RetentionAtStartRemovesTheOldestWholeSessionsOnly) {
  store::test::TempFolder folder;
  const auto db = folder.file("retention.db");
  const auto ids = old_sessions(db, 4, 4000);
  double limit_mib = 0;
  {
    store::SessionStore store(db);
    const double total = static_cast<double>(store.used_bytes());
    const double per_session = total / 4;  // the schema's own pages are a rounding error here
    // Room for two and a half sessions: the two oldest must go, the others stay.
    limit_mib = (total - 1.5 * per_session) / 1048576.0;
    std::printf("[ figures  ] 4 sessions of 4000 samples: %.2f MiB in use; limit %.2f MiB\n",
                total / 1048576.0, limit_mib);
  }
  char limit[32];
  std::snprintf(limit, sizeof limit, "%.3f", limit_mib);
  {
    Child child(station_args(db, 0.3, {"--retention-max-mb", limit}), folder.path(), "size");
    const auto code = child.wait(std::chrono::seconds(60));
    ASSERT_TRUE(code);
    ASSERT_EQ(*code, 0) << child.err();
    EXPECT_NE(child.out().find("retention removed 2 old sessions"), std::string::npos)
        << child.out();
  }
  {
    store::SessionStore store(db);
    const store::SessionPage page = store.list_sessions(1, 10);
    ASSERT_EQ(page.total, 3);
    EXPECT_EQ(page.sessions[2].id, ids[2]);
    EXPECT_EQ(page.sessions[1].id, ids[3]);
    EXPECT_GT(page.sessions[0].id, ids[3]) << "the new session is there";
    EXPECT_EQ(page.sessions[2].sample_count, 4000);
    EXPECT_EQ(page.sessions[1].sample_count, 4000);
    for (const std::int64_t gone : {ids[0], ids[1]}) {
      EXPECT_EQ(store.database().query_int("SELECT COUNT(*) FROM samples WHERE session_id = " +
                                           std::to_string(gone)),
                0);
    }
    for (const std::int64_t kept : {ids[2], ids[3]}) {
      EXPECT_EQ(store.database().query_int("SELECT COUNT(*) FROM samples WHERE session_id = " +
                                           std::to_string(kept)),
                4000);
    }
    // Session ids[2] ended 40 days ago (and started just before).
    store.database().exec(
        "UPDATE sessions SET started_at = strftime('%Y-%m-%dT%H:%M:%fZ', 'now', '-40 days',"
        " '-1 hour'), ended_at = strftime('%Y-%m-%dT%H:%M:%fZ', 'now', '-40 days') WHERE id = " +
        std::to_string(ids[2]));
  }
  {
    Child child(station_args(db, 0.3, {"--retention-days", "30", "--retention-max-mb", "0"}),
                folder.path(), "age");
    const auto code = child.wait(std::chrono::seconds(60));
    ASSERT_TRUE(code);
    ASSERT_EQ(*code, 0) << child.err();
    EXPECT_NE(child.out().find("retention removed 1 old session "), std::string::npos)
        << child.out();
  }
  store::SessionStore store(db);
  const store::SessionPage page = store.list_sessions(1, 10);
  ASSERT_EQ(page.total, 3);
  EXPECT_EQ(page.sessions[2].id, ids[3]);
  EXPECT_EQ(page.sessions[2].sample_count, 4000);
  EXPECT_EQ(store.database().query_text("PRAGMA integrity_check"), "ok");
}

}  // namespace
}  // namespace krhr::test

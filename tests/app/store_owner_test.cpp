// One station per session store, tried with two processes (issue 13): the second is refused,
// naming the first's process, before it touches anything; the first's running session is never
// closed or deleted (retention included, also the periodic one); a damaged file is refused.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "server/store/session_store.hpp"
#include "tests/app/app_test_station.hpp"
#include "tests/app/cli_test_support.hpp"
#include "tests/store/store_test_support.hpp"

namespace krhr::app {
namespace {

using namespace std::chrono_literals;
using test::KrhrChild;

// `n` ended sessions of `samples` samples each.
void old_sessions(const std::filesystem::path& db, int n, std::size_t samples) {
  store::SessionStore store(db);
  for (int i = 0; i < n; ++i) {
    const std::int64_t id = store.begin_session("old", "{}", 1000);
    store::test::write_session_data(db, id, store::test::synthetic_samples(samples, 1000));
    store.end_session(id, store::EndReason::kStopped);
  }
}

nlohmann::json running_session(unsigned short port) {
  const nlohmann::json list = test::api_get(port, "/api/sessions").json();
  for (const auto& s : list["sessions"]) {
    if (s["running"].get<bool>()) return s;
  }
  return nullptr;
}

TEST(StoreOwner, ASecondStationOnTheSameDatabaseIsRefusedAndTheFirstLosesNothing) {
  store::test::TempFolder folder;
  const auto db = folder.file("shared.db");
  old_sessions(db, 2, 2000);
  KrhrChild first(test::sim_args(db), folder.path(), "first");
  const auto port = first.port(60s);
  ASSERT_TRUE(port) << first.out() << first.err();
  const nlohmann::json mine = running_session(*port);
  ASSERT_FALSE(mine.is_null());

  // The second one, with a retention that would delete everything it could.
  KrhrChild second(test::sim_args(db, {"--retention-max-mb", "0.001"}), folder.path(), "second");
  const auto code = second.wait(60s);
  ASSERT_TRUE(code) << "the second station runs";
  EXPECT_EQ(*code, 1) << second.err();
  const std::string err = second.err();
  EXPECT_NE(err.find(db.string() + " is in use by process "), std::string::npos) << err;
  EXPECT_NE(err.find("krhr"), std::string::npos) << "names the owner's command: " << err;
  EXPECT_EQ(second.out().find("operator station at"), std::string::npos) << second.out();

  // The first goes on recording in its session, which is still running; nothing was deleted.
  const std::int64_t count0 = mine["sample_count"];
  ASSERT_TRUE(test::eventually(
      [&] {
        const auto now = running_session(*port);
        return !now.is_null() && now["id"] == mine["id"] &&
               now["sample_count"].get<std::int64_t>() > count0 + 100;
      },
      60s))
      << "the first station's session stopped growing";
  EXPECT_EQ(test::api_get(*port, "/api/sessions").json()["total"], 3);
  first.signal(SIGTERM);
  const auto first_code = first.wait(60s);
  ASSERT_TRUE(first_code);
  EXPECT_EQ(*first_code, 0) << first.err();
  store::SessionStore store(db);
  const auto d = store.session(mine["id"].get<std::int64_t>());
  EXPECT_EQ(d.end_reason, store::EndReason::kStopped);
  EXPECT_EQ(d.samples_lost, 0);
  EXPECT_EQ(store.list_sessions(1, 10).total, 3);
  EXPECT_EQ(store.database().query_text("PRAGMA integrity_check"), "ok");
}

TEST(StoreOwner, RetentionRunsPeriodicallyAndNeverTouchesTheRunningSession) {
  store::test::TempFolder folder;
  const auto db = folder.file("retention.db");
  old_sessions(db, 2, 1500);  // about 1.6 MiB: under the limit at start
  KrhrChild station(test::sim_args(db, {"--retention-max-mb", "3", "--retention-interval-s", "0.5",
                                        "--log-hz", "0"}),
                    folder.path(), "station");
  const auto port = station.port(60s);
  ASSERT_TRUE(port) << station.out() << station.err();
  EXPECT_EQ(station.out().find("retention removed"), std::string::npos) << "nothing at start";
  const std::int64_t mine = running_session(*port)["id"];
  // Every cycle logged (about 0.55 MB/s): the store passes 3 MiB within seconds, and the
  // periodic retention deletes the old sessions, oldest first, never the running one.
  ASSERT_TRUE(test::eventually(
      [&] { return test::api_get(*port, "/api/sessions").json()["total"] == 1; }, 60s))
      << "the periodic retention did not run";
  const auto status = test::api_get(*port, "/api/status").json();
  EXPECT_EQ(status["store"]["retention"]["sessions_deleted"], 2) << status.dump();
  // The running session alone passes the limit (about 5500 samples) and stays.
  ASSERT_TRUE(test::eventually(
      [&] { return running_session(*port)["sample_count"].get<std::int64_t>() > 8000; }, 60s));
  EXPECT_EQ(running_session(*port)["id"], mine);
  EXPECT_EQ(test::api_get(*port, "/api/sessions").json()["total"], 1);
  station.signal(SIGTERM);
  const auto code = station.wait(60s);
  ASSERT_TRUE(code);
  EXPECT_EQ(*code, 0) << station.err();
  store::SessionStore store(db);
  EXPECT_EQ(store.session(mine).end_reason, store::EndReason::kStopped);
  EXPECT_EQ(store.database().query_text("PRAGMA integrity_check"), "ok");
}

TEST(StoreOwner, ADamagedDatabaseIsRefusedAndNeverWritten) {
  store::test::TempFolder folder;
  const auto db = folder.file("damaged.db");
  old_sessions(db, 1, 6000);
  {
    store::SessionStore store(db);
    store.database().exec("PRAGMA wal_checkpoint(TRUNCATE)");
  }
  {
    std::fstream f(db, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(std::filesystem::file_size(db) / 2));
    const std::string garbage(16384, '\x33');
    f.write(garbage.data(), static_cast<std::streamsize>(garbage.size()));
  }
  const auto bytes = [&] {
    std::ifstream in(db, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  };
  const std::string before = bytes();
  KrhrChild station(test::sim_args(db), folder.path(), "damaged");
  const auto code = station.wait(60s);
  ASSERT_TRUE(code);
  EXPECT_EQ(*code, 1);
  EXPECT_NE(station.err().find("is damaged (quick_check:"), std::string::npos) << station.err();
  EXPECT_EQ(bytes(), before) << "the damaged file was written";
}

}  // namespace
}  // namespace krhr::app

#include "server/store/migrations.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "server/store/database.hpp"
#include "server/store/param_store.hpp"
#include "server/store/session_store.hpp"
#include "server/store/store_error.hpp"
#include "tests/store/store_test_support.hpp"

namespace krhr::store {
namespace {

std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::int64_t table_count(Database& db) {
  return db.query_int("SELECT COUNT(*) FROM sqlite_master WHERE type = 'table'");
}

TEST(Migrations, BuiltinSetIsTheSchemaFolderVerbatim) {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(
           std::filesystem::path(KRHR_SOURCE_DIR) / "schema" / "migrations")) {
    if (entry.path().extension() == ".sql") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  const auto builtin = builtin_migrations();
  ASSERT_EQ(builtin.size(), files.size());
  for (std::size_t i = 0; i < files.size(); ++i) {
    EXPECT_EQ(builtin[i].version, static_cast<int>(i) + 1);
    const std::string stem = files[i].stem().string();
    EXPECT_EQ(stem.substr(stem.find('_') + 1), builtin[i].name);
    EXPECT_EQ(read_text(files[i]), builtin[i].sql) << files[i];
  }
  EXPECT_EQ(supported_schema_version(), builtin.back().version);
  EXPECT_GE(supported_schema_version(), 2) << "the upgrade tests need at least two migrations";
}

TEST(Migrations, AnEmptyFileIsBroughtToTheLatestVersion) {
  test::TempFolder folder;
  SessionStore store(folder.file("new.db"));
  Database& db = store.database();
  EXPECT_EQ(db.query_int("PRAGMA user_version"), supported_schema_version());
  for (const char* table : {"sessions", "samples", "events", "param_changes", "programs",
                            "waypoints", "black_boxes", "black_box_samples"}) {
    EXPECT_EQ(db.query_int("SELECT COUNT(*) FROM sqlite_master WHERE type = 'table' AND name = '" +
                           std::string(table) + "'"),
              1)
        << table;
  }
  EXPECT_EQ(db.query_text("PRAGMA integrity_check"), "ok");
}

TEST(Migrations, EveryConnectionUsesWalWithAutomaticCheckpointsOff) {
  test::TempFolder folder;
  SessionStore store(folder.file("pragmas.db"));
  Database& db = store.database();
  EXPECT_EQ(db.query_text("PRAGMA journal_mode"), "wal");
  EXPECT_EQ(db.query_int("PRAGMA synchronous"), 1);  // NORMAL
  EXPECT_EQ(db.query_int("PRAGMA foreign_keys"), 1);
  EXPECT_EQ(db.query_int("PRAGMA wal_autocheckpoint"), 0);
  EXPECT_EQ(db.query_int("PRAGMA page_size"), 16384);
}

TEST(Migrations, AVersion1DatabaseIsUpgradedAndKeepsItsData) {
  test::TempFolder folder;
  const auto file = folder.file("v1.db");
  {
    Database db(file);
    ASSERT_EQ(migrate(db, builtin_migrations().first(1)), 1);
    EXPECT_EQ(db.query_int("SELECT COUNT(*) FROM sqlite_master WHERE name = 'programs'"), 0);
    db.exec(
        "INSERT INTO sessions (id, started_at, ended_at, end_reason, software_version,"
        " sample_rate_hz) VALUES (7, '2024-01-01T00:00:00.000Z', '2024-01-01T00:01:00.000Z',"
        " 'stopped', '0.0.1', 1000)");
  }
  SessionStore store(file);
  EXPECT_EQ(store.database().query_int("PRAGMA user_version"), supported_schema_version());
  const SessionDetails old = store.session(7);
  EXPECT_EQ(old.software_version, "0.0.1");
  EXPECT_DOUBLE_EQ(old.duration_s, 60.0);
  store.save_program("after upgrade", std::vector<Waypoint>(2));
  EXPECT_EQ(store.load_program("after upgrade").waypoints.size(), 2u);
}

TEST(Migrations, AVersion3DatabaseGetsBlendRadii) {
  test::TempFolder folder;
  const auto file = folder.file("previous.db");
  const int previous = 3;
  {
    Database db(file);
    ASSERT_EQ(migrate(db, builtin_migrations().first(static_cast<std::size_t>(previous))),
              previous);
    // Version 3 had programs without blend radii.
    db.exec(
        "INSERT INTO programs (id, name, created_at, updated_at) VALUES (4, 'taught',"
        " '2024-01-01T00:00:00.000Z', '2024-01-01T00:00:00.000Z');"
        "INSERT INTO waypoints (program_id, idx, p_x, p_y, p_z, q_w, q_x, q_y, q_z,"
        " gripper_opening, dwell_s, speed_m_s) VALUES (4, 0, 0.01, 0.02, 0.3, 1, 0, 0, 0, 0.03,"
        " 0.5, 0.05), (4, 1, 0.04, 0.02, 0.3, 1, 0, 0, 0, 0.02, 0, NULL)");
  }
  SessionStore store(file);
  EXPECT_EQ(store.database().query_int("PRAGMA user_version"), supported_schema_version());
  EXPECT_EQ(store.database().query_int("SELECT COUNT(*) FROM pragma_foreign_key_check"), 0);
  const Program old = store.load_program("taught");
  ASSERT_EQ(old.waypoints.size(), 2u);
  EXPECT_EQ(old.waypoints[0].p_m[1], 0.02);
  EXPECT_EQ(old.waypoints[0].speed_m_s, 0.05);
  EXPECT_EQ(old.waypoints[1].speed_m_s, std::nullopt);
  EXPECT_EQ(old.waypoints[0].blend_m, std::nullopt) << "upgraded waypoints stop at their pose";
  EXPECT_EQ(old.waypoints[1].blend_m, std::nullopt);
  Program blended = old;
  blended.waypoints[1].blend_m = 0.01;
  store.save_program("taught", blended.waypoints);
  EXPECT_EQ(store.load_program("taught").waypoints[1].blend_m, 0.01);
  EXPECT_THROW(store.database().exec("UPDATE waypoints SET blend_m = -1"), StoreError)
      << "the CHECK of the new column holds";
}

TEST(Migrations, AVersion4DatabaseGetsTheLoggingOutcome) {
  test::TempFolder folder;
  const auto file = folder.file("previous.db");
  const int previous = 4;
  {
    Database db(file);
    ASSERT_EQ(migrate(db, builtin_migrations().first(static_cast<std::size_t>(previous))),
              previous);
    // Version 4 had sessions without samples_lost and end_detail.
    db.exec(
        "INSERT INTO sessions (id, started_at, ended_at, end_reason, software_version,"
        " sample_rate_hz, sample_count) VALUES (7, '2024-01-01T00:00:00.000Z',"
        " '2024-01-01T00:01:00.000Z', 'stopped', '0.0.9', 1000, 0)");
  }
  SessionStore store(file);
  EXPECT_EQ(store.database().query_int("PRAGMA user_version"), supported_schema_version());
  EXPECT_EQ(store.database().query_int("SELECT COUNT(*) FROM pragma_foreign_key_check"), 0);
  const SessionDetails old = store.session(7);
  EXPECT_EQ(old.end_reason, EndReason::kStopped);
  EXPECT_EQ(old.samples_lost, 0) << "an upgraded session lost nothing that it knows of";
  EXPECT_EQ(old.end_detail, "");
  const std::int64_t id = store.begin_session("v", "{}", 1000);
  store.end_session(id, EndReason::kStopped, "logging stopped 1 time(s)", 12);
  const SessionDetails now = store.session(id);
  EXPECT_EQ(now.samples_lost, 12);
  EXPECT_EQ(now.end_detail, "logging stopped 1 time(s)");
  EXPECT_THROW(store.database().exec("UPDATE sessions SET end_detail = NULL"), StoreError)
      << "the new column is NOT NULL";
}

TEST(Migrations, TheVersionBeforeTheLatestIsUpgraded) {
  test::TempFolder folder;
  const auto file = folder.file("previous.db");
  const int previous = supported_schema_version() - 1;
  ASSERT_EQ(previous, 5) << "update this test's data for the migration before the latest";
  std::int64_t id = 0;
  {
    Database db(file);
    ASSERT_EQ(migrate(db, builtin_migrations().first(static_cast<std::size_t>(previous))),
              previous);
    // Version 5 had no live parameters, parameter sets or sample overview.
    db.exec(
        "INSERT INTO sessions (id, started_at, ended_at, end_reason, software_version,"
        " sample_rate_hz) VALUES (3, '2024-01-01T00:00:00.000Z', '2024-01-01T00:01:00.000Z',"
        " 'stopped', 'old', 1000)");
    id = 3;
  }
  SessionStore store(file);
  EXPECT_EQ(store.database().query_int("PRAGMA user_version"), supported_schema_version());
  EXPECT_EQ(store.database().query_int("SELECT COUNT(*) FROM live_params"), 0);
  EXPECT_EQ(store.database().query_int("SELECT COUNT(*) FROM param_sets"), 0);
  EXPECT_EQ(store.database().query_int("SELECT COUNT(*) FROM sample_overview"), 0);
  EXPECT_EQ(store.session(id).software_version, "old");
  // The new tables work on the upgraded file.
  ParamStore params(store.database());
  (void)params.save_set("after upgrade", "", {{"hold_damping", 0.3}});
  EXPECT_EQ(params.list_sets().size(), 1u);
}

TEST(Migrations, ADatabaseFromANewerKrhrIsRefusedWithFileAndVersions) {
  test::TempFolder folder;
  const auto file = folder.file("future.db");
  const int future = supported_schema_version() + 5;
  {
    Database db(file);
    db.exec("PRAGMA user_version = " + std::to_string(future));
  }
  try {
    SessionStore store(file);
    FAIL() << "opened a database of schema version " << future;
  } catch (const SchemaVersionError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(file.string()), std::string::npos) << message;
    EXPECT_NE(message.find("version " + std::to_string(future)), std::string::npos) << message;
    EXPECT_NE(message.find("(" + std::to_string(supported_schema_version()) + ")"),
              std::string::npos)
        << message;
  }
  Database db(file);
  EXPECT_EQ(db.query_int("PRAGMA user_version"), future);
  EXPECT_EQ(table_count(db), 0);
}

TEST(Migrations, AFailingMigrationLeavesTheDatabaseAsItWas) {
  test::TempFolder folder;
  Database db(folder.file("broken.db"));
  const Migration broken[] = {{1, "good", "CREATE TABLE a (x INTEGER);"},
                              {2, "bad", "CREATE TABLE b (y INTEGER); SELECT * FROM missing;"}};
  try {
    migrate(db, broken);
    FAIL() << "a broken migration was applied";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("migration 2 (bad)"), std::string::npos) << e.what();
  }
  EXPECT_EQ(db.query_int("PRAGMA user_version"), 0);
  EXPECT_EQ(table_count(db), 0);
}

TEST(Migrations, NumberingWithAGapIsRejected) {
  test::TempFolder folder;
  Database db(folder.file("gap.db"));
  const Migration gap[] = {{1, "one", "CREATE TABLE a (x);"}, {3, "three", "CREATE TABLE c (x);"}};
  EXPECT_THROW(migrate(db, gap), StoreError);
  EXPECT_EQ(table_count(db), 0);
}

TEST(Migrations, MigratingAnUpToDateDatabaseChangesNothing) {
  test::TempFolder folder;
  Database db(folder.file("twice.db"));
  EXPECT_EQ(migrate(db), supported_schema_version());
  const std::int64_t tables = table_count(db);
  EXPECT_EQ(migrate(db), supported_schema_version());
  EXPECT_EQ(table_count(db), tables);
}

}  // namespace
}  // namespace krhr::store

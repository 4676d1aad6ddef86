#include "server/store/migrations.hpp"

#include <string>

#include "server/store/database.hpp"
#include "server/store/store_error.hpp"
#include "server/store/transaction.hpp"

namespace krhr::store {

int supported_schema_version() noexcept {
  const auto all = builtin_migrations();
  return all.empty() ? 0 : all.back().version;
}

namespace {
void check_numbering(const Database& db, std::span<const Migration> migrations) {
  for (std::size_t i = 0; i < migrations.size(); ++i) {
    if (migrations[i].version != static_cast<int>(i) + 1) {
      throw StoreError(db.path().string() + ": migration '" + std::string(migrations[i].name) +
                       "' has version " + std::to_string(migrations[i].version) + " at position " +
                       std::to_string(i + 1) +
                       "; migrations must be numbered 1, 2, 3, ... without gaps");
    }
  }
}
}  // namespace

int migrate(Database& db, std::span<const Migration> migrations) {
  check_numbering(db, migrations);
  const int target = migrations.empty() ? 0 : migrations.back().version;
  const auto check_version = [&](int current) {
    if (current > target) {
      throw SchemaVersionError(db.path().string() + ": the database has schema version " +
                               std::to_string(current) + ", newer than this krhr supports (" +
                               std::to_string(target) +
                               "); use a newer krhr or another database file (--db FILE)");
    }
    if (current < 0) {
      throw StoreError(db.path().string() + ": the database has schema version " +
                       std::to_string(current) + "; a krhr database has version 0 to " +
                       std::to_string(target));
    }
    return current;
  };
  // Up to date (the common case): no write lock, so opening never waits for the writer.
  if (check_version(static_cast<int>(db.query_int("PRAGMA user_version"))) == target) {
    return target;
  }
  Transaction transaction(db);
  const int current = check_version(static_cast<int>(db.query_int("PRAGMA user_version")));
  if (current == target) return current;  // another connection migrated it meanwhile
  for (const Migration& m : migrations.subspan(static_cast<std::size_t>(current))) {
    try {
      db.exec(m.sql);
    } catch (const StoreError& e) {
      throw StoreError("migration " + std::to_string(m.version) + " (" + std::string(m.name) +
                       ") failed: " + e.what());
    }
  }
  db.exec("PRAGMA user_version = " + std::to_string(target));
  transaction.commit();
  return target;
}

}  // namespace krhr::store

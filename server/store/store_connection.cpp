#include "server/store/store_connection.hpp"

#include <string>
#include <system_error>

#include "server/store/migrations.hpp"
#include "server/store/statement.hpp"
#include "server/store/store_error.hpp"

namespace krhr::store {

namespace {

void quick_check(Database& db) {
  std::string result;
  try {
    Statement check(db, "PRAGMA quick_check(5)");
    while (check.step()) {
      const std::string line = check.column_text(0);
      if (line == "ok") return;
      result.append(result.empty() ? "" : "; ").append(line);
    }
  } catch (const StoreError& e) {
    result = e.what();
  }
  throw StoreError(db.path().string() + " is damaged (quick_check: " + result.substr(0, 300) +
                   "); it was left untouched: move it aside (or recover it with sqlite3's "
                   ".recover) and start with another --db FILE");
}

}  // namespace

Database open_store_connection(const std::filesystem::path& file, StoreCheck check) {
  if (file.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(file.parent_path(), ec);
    if (ec) {
      throw StoreError(file.string() + ": cannot create the folder " + file.parent_path().string() +
                       ": " + ec.message());
    }
  }
  Database db(file);
  db.set_busy_timeout_ms(kBusyTimeout_ms);
  if (check == StoreCheck::kQuickCheck) quick_check(db);
  // Rows are ~550 bytes: 16 KiB pages waste less than 4 KiB ones (measured ~550 vs ~610 bytes
  // per sample). Only takes effect on a new file, and must come before WAL mode is set.
  db.exec("PRAGMA page_size = 16384");
  const std::string mode = db.query_text("PRAGMA journal_mode = WAL");
  if (mode != "wal") {
    throw StoreError(file.string() + ": cannot use write-ahead logging (journal mode is '" + mode +
                     "'); the store needs a file on a local file system");
  }
  db.exec(
      "PRAGMA synchronous = NORMAL;"
      "PRAGMA foreign_keys = ON;"
      "PRAGMA wal_autocheckpoint = 0;");
  migrate(db);
  return db;
}

}  // namespace krhr::store

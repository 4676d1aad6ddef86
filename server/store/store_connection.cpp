#include "server/store/store_connection.hpp"

#include <string>
#include <system_error>

#include "server/store/migrations.hpp"
#include "server/store/store_error.hpp"

namespace krhr::store {

Database open_store_connection(const std::filesystem::path& file) {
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

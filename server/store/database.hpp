#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

struct sqlite3;

namespace krhr::store {

// One SQLite connection (RAII). Opens or creates the file; closes it in the destructor. Errors
// are StoreError naming the file, the SQLite message and the statement that failed.
// A Database is used by one thread at a time.
class Database {
 public:
  explicit Database(std::filesystem::path file);
  ~Database();
  Database(Database&& other) noexcept;
  Database& operator=(Database&& other) noexcept;
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  // Runs one or more statements that return no rows of interest.
  void exec(std::string_view sql);
  // Runs a statement whose first row's first column is an integer (e.g. a PRAGMA).
  [[nodiscard]] std::int64_t query_int(std::string_view sql);
  [[nodiscard]] std::string query_text(std::string_view sql);

  [[nodiscard]] std::int64_t last_insert_rowid() const noexcept;
  // Rows changed by the last INSERT, UPDATE or DELETE.
  [[nodiscard]] std::int64_t changes() const noexcept;
  [[nodiscard]] sqlite3* handle() const noexcept { return db_; }
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }

  // How long a statement waits for another connection's write lock before failing (0 = never).
  void set_busy_timeout_ms(int timeout_ms);

  // Throws StoreError for the SQLite result code `rc` of an operation on this connection.
  [[noreturn]] void fail(int rc, std::string_view what) const;

 private:
  void close() noexcept;

  std::filesystem::path path_;
  sqlite3* db_ = nullptr;
};

}  // namespace krhr::store

#include "server/store/database.hpp"

#include <sqlite3.h>

#include <utility>

#include "server/store/statement.hpp"
#include "server/store/store_error.hpp"

namespace krhr::store {

Database::Database(std::filesystem::path file) : path_(std::move(file)) {
  const int rc =
      sqlite3_open_v2(path_.c_str(), &db_,
                      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX, nullptr);
  if (rc != SQLITE_OK) {
    const std::string message = db_ != nullptr ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
    close();
    throw StoreError(path_.string() + ": cannot open the database: " + message);
  }
  sqlite3_extended_result_codes(db_, 1);
}

Database::~Database() {
  close();
}

Database::Database(Database&& other) noexcept
    : path_(std::move(other.path_)), db_(std::exchange(other.db_, nullptr)) {}

Database& Database::operator=(Database&& other) noexcept {
  if (this != &other) {
    close();
    path_ = std::move(other.path_);
    db_ = std::exchange(other.db_, nullptr);
  }
  return *this;
}

void Database::close() noexcept {
  // close_v2 defers the close until the last statement is finalized, so no handle is leaked
  // even if a Statement outlives its Database by mistake.
  if (db_ != nullptr) sqlite3_close_v2(std::exchange(db_, nullptr));
}

void Database::exec(std::string_view sql) {
  const std::string text(sql);
  char* message = nullptr;
  const int rc = sqlite3_exec(db_, text.c_str(), nullptr, nullptr, &message);
  if (rc != SQLITE_OK) {
    const std::string reason = message != nullptr ? message : sqlite3_errstr(rc);
    sqlite3_free(message);
    const std::string head = text.substr(0, 80);
    const std::string what = path_.string() + ": " + reason + " (" + sqlite3_errstr(rc) + ") in '" +
                             head + (text.size() > head.size() ? "...'" : "'");
    if ((rc & 0xff) == SQLITE_FULL) throw StoreFullError(what);
    throw StoreError(what);
  }
}

std::int64_t Database::query_int(std::string_view sql) {
  Statement statement(*this, sql);
  if (!statement.step())
    throw StoreError(path_.string() + ": no row from '" + std::string(sql) + "'");
  return statement.column_int64(0);
}

std::string Database::query_text(std::string_view sql) {
  Statement statement(*this, sql);
  if (!statement.step())
    throw StoreError(path_.string() + ": no row from '" + std::string(sql) + "'");
  return statement.column_text(0);
}

std::int64_t Database::last_insert_rowid() const noexcept {
  return sqlite3_last_insert_rowid(db_);
}

std::int64_t Database::changes() const noexcept {
  return sqlite3_changes64(db_);
}

void Database::set_busy_timeout_ms(int timeout_ms) {
  const int rc = sqlite3_busy_timeout(db_, timeout_ms);
  if (rc != SQLITE_OK) fail(rc, "setting the busy timeout");
}

void Database::fail(int rc, std::string_view what) const {
  const char* detail =
      db_ != nullptr && sqlite3_errcode(db_) == rc ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
  const std::string message = path_.string() + ": " + std::string(what) + ": " + detail;
  if ((rc & 0xff) == SQLITE_FULL) throw StoreFullError(message);
  throw StoreError(message);
}

}  // namespace krhr::store

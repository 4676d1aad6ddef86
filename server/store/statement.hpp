#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

struct sqlite3_stmt;

namespace krhr::store {

class Database;

// A prepared statement (RAII). Parameters are 1-based, columns 0-based, as in SQLite.
//
//   Statement insert(db, "INSERT INTO t(a, b) VALUES (?, ?)");
//   insert.bind(1, 2.5).bind(2, "x").run();   // run() steps to the end and resets
//
// Text bound with bind() is copied by SQLite unless it is bind_static() (string literals).
class Statement {
 public:
  Statement(Database& db, std::string_view sql);
  ~Statement();
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&& other) noexcept;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int index, double value);  // NaN is stored as NULL
  Statement& bind(int index, std::int64_t value);
  Statement& bind(int index, int value) { return bind(index, static_cast<std::int64_t>(value)); }
  Statement& bind(int index, std::string_view value);
  Statement& bind(int index, const char* value) { return bind(index, std::string_view(value)); }
  Statement& bind(int index, const std::string& value) {
    return bind(index, std::string_view(value));
  }
  Statement& bind(int index, std::nullopt_t);
  Statement& bind(int index, const std::optional<double>& value);
  Statement& bind(int index, const std::optional<std::string>& value);
  // For text that outlives the statement's use (string literals, to_string() of enums).
  Statement& bind_static(int index, std::string_view value);
  // Bytes, copied by SQLite.
  Statement& bind_blob(int index, std::string_view bytes);

  // Advances to the next row: true if there is one, false when done.
  bool step();
  // Steps a statement that returns no rows to completion, then resets it for the next use.
  void run();
  // Makes the statement ready to run again; bound values stay.
  void reset() noexcept;

  [[nodiscard]] bool column_is_null(int column) const noexcept;
  // NULL reads as NaN: REAL columns store a logged NaN as NULL.
  [[nodiscard]] double column_double(int column) const noexcept;
  [[nodiscard]] std::optional<double> column_optional_double(int column) const noexcept;
  [[nodiscard]] std::int64_t column_int64(int column) const noexcept;
  [[nodiscard]] std::string column_text(int column) const;
  [[nodiscard]] std::optional<std::string> column_optional_text(int column) const;
  // Valid until the next step(), reset() or column call on this column.
  [[nodiscard]] std::string_view column_text_view(int column) const noexcept;
  [[nodiscard]] std::string_view column_blob(int column) const noexcept;
  [[nodiscard]] std::string_view column_name(int column) const noexcept;
  [[nodiscard]] int column_count() const noexcept;

 private:
  void check_bind(int rc, int index);

  Database* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

}  // namespace krhr::store

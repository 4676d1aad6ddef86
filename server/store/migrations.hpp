#pragma once

#include <span>
#include <string_view>

namespace krhr::store {

class Database;

// One numbered file of schema/migrations/ (`0002_programs.sql` -> {2, "programs", <its SQL>}).
struct Migration {
  int version;
  std::string_view name;
  std::string_view sql;
};

// The migrations compiled into this binary, in version order 1, 2, ... (generated at build time
// from schema/migrations/, so the binary needs no files at run time).
[[nodiscard]] std::span<const Migration> builtin_migrations() noexcept;

// The schema version this binary writes: the version of its last migration.
[[nodiscard]] int supported_schema_version() noexcept;

// Brings the database to the last of `migrations` (their versions must be 1, 2, ... N): applies
// those newer than its `PRAGMA user_version` in one transaction and sets user_version to N.
// A database at a version above N is refused with SchemaVersionError naming the file, its
// version and N. Returns the version the database is at afterwards.
int migrate(Database& db, std::span<const Migration> migrations = builtin_migrations());

}  // namespace krhr::store
